"""Datasets: grasp shards (synthesis output), episodes, loaders and exporters."""

from dexfactory.data.shards import GraspTable, ShardStore, load_manifest, open_grasps, read_shard, write_shard

__all__ = ["GraspTable", "ShardStore", "load_manifest", "open_grasps", "read_shard", "write_shard"]
