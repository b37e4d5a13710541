"""Datasets: the grasp record and its shards (synthesis output), episodes, loaders and exporters."""

from dexfactory.data.record import RECORD, Column, Grasps, build_record
from dexfactory.data.shards import GraspTable, ShardStore, load_manifest, open_grasps, read_shard, write_shard

__all__ = ["RECORD", "Column", "GraspTable", "Grasps", "ShardStore", "build_record", "load_manifest", "open_grasps",
           "read_shard", "write_shard"]
