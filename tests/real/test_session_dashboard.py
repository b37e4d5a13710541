"""End to end: a 6-demo simulated session (plan -> collect -> QA -> coverage), the CLI, and the
Streamlit dashboard checked in headless Chromium against the episode files."""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from dexfactory.data.episodes import check_episode, list_episodes
from dexfactory.real.cli import app
from dexfactory.real.qa import qa_directory

ROOT = Path(__file__).resolve().parents[2]
SCREENSHOT = ROOT / "runs" / "real" / "dashboard.png"


@pytest.fixture(scope="module")
def session_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("session")
    plan = out / "plan.json"
    runner = CliRunner()
    res = runner.invoke(app, ["plan", "--out", str(plan), "--demos", "6", "--hand", "leap"])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["collect", "--out", str(out), "--plan", str(plan), "--robot", "sim",
                              "--operator", "scripted"])
    assert res.exit_code == 0, res.output
    return out


def test_session_end_to_end(session_dir):
    episodes = list_episodes(session_dir)
    assert len(episodes) == 6
    assert all(check_episode(p) == [] for p in episodes)
    assert len(list((session_dir / "practice").glob("*.h5"))) == 1        # warm-up kept out
    report = json.loads((session_dir / "qa_report.json").read_text())
    assert report["summary"]["episodes"] == 6
    for r in report["episodes"]:
        assert r["accepted"] == (not r["reasons"])                      # every rejection has reasons
    cov = json.loads((session_dir / "coverage.json").read_text())
    assert sum(c["recorded"] for c in cov) == 6
    assert sum(c["accepted"] for c in cov) == report["summary"]["accepted"]
    summary = json.loads((session_dir / "session_summary.json").read_text())
    assert summary["recorded"] == 7 and summary["practice"] == 1


def test_cli_qa_lists_reasons(session_dir):
    res = CliRunner().invoke(app, ["qa", str(session_dir)])
    assert res.exit_code == 0 and "6 episodes" in res.output


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.skipif(not (shutil.which("chromium") and shutil.which("chromedriver")),
                    reason="needs chromium + chromium-driver (apt-get install -y chromium chromium-driver)")
def test_dashboard_in_headless_chromium(session_dir, tmp_path):
    pytest.importorskip("streamlit")
    webdriver = pytest.importorskip("selenium.webdriver")
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support import expected_conditions as EC
    from selenium.webdriver.support.ui import WebDriverWait

    from dexfactory.real.dashboard import dashboard_tables

    port = _free_port()
    script = ROOT / "dexfactory" / "real" / "dashboard.py"
    env = dict(os.environ, STREAMLIT_BROWSER_GATHER_USAGE_STATS="false")
    server = subprocess.Popen([sys.executable, "-m", "streamlit", "run", str(script), "--server.port", str(port),
                               "--server.address", "127.0.0.1", "--server.headless", "true", "--", str(session_dir)],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env, cwd=tmp_path)
    opts = webdriver.ChromeOptions()
    opts.binary_location = shutil.which("chromium")
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--disable-dev-shm-usage", f"--user-data-dir={tmp_path / 'chrome'}", "--window-size=1400,2400"):
        opts.add_argument(flag)
    driver = None
    try:
        deadline = time.time() + 60
        while time.time() < deadline:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                time.sleep(0.5)
        driver = webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=opts)
        driver.get(f"http://127.0.0.1:{port}")
        WebDriverWait(driver, 90).until(EC.presence_of_element_located((By.CSS_SELECTOR, '[data-testid="stTable"]')))
        WebDriverWait(driver, 30).until(lambda d: len(d.find_elements(By.CSS_SELECTOR, '[data-testid="stTable"]')) >= 4)
        time.sleep(1.0)
        metrics = {}
        for m in driver.find_elements(By.CSS_SELECTOR, '[data-testid="stMetric"]'):
            label = m.find_element(By.CSS_SELECTOR, '[data-testid="stMetricLabel"]').text.strip()
            metrics[label] = int(m.find_element(By.CSS_SELECTOR, '[data-testid="stMetricValue"]').text)
        # numbers shown == numbers in the episode files (QA recomputed from the files, not the report)
        report = qa_directory(session_dir, write=False)
        assert metrics["episodes"] == len(list_episodes(session_dir)) == report["summary"]["episodes"]
        assert metrics["accepted"] == report["summary"]["accepted"]
        assert metrics["rejected"] == report["summary"]["rejected"]
        assert metrics["success"] == sum(r["success"] for r in report["episodes"])
        tables = dashboard_tables(session_dir)
        page = driver.find_element(By.TAG_NAME, "body").text
        for row in tables["coverage"]:
            assert row["grasp type"] in page and row["category"] in page
        for row in tables["flagged"]:
            assert row["episode"] in page
        cov_table = driver.find_elements(By.CSS_SELECTOR, '[data-testid="stTable"]')[0]
        shown = sum(int(tr.find_elements(By.TAG_NAME, "td")[2].text)
                    for tr in cov_table.find_elements(By.CSS_SELECTOR, "tbody tr"))
        assert shown == len(list_episodes(session_dir))                   # "recorded" column
        SCREENSHOT.parent.mkdir(parents=True, exist_ok=True)
        driver.save_screenshot(str(SCREENSHOT))
        assert SCREENSHOT.stat().st_size > 10_000
    finally:
        if driver is not None:
            driver.quit()
        server.terminate()
        try:
            server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            server.kill()
