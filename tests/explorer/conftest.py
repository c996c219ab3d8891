"""Fixtures for the explorer page: the real `ftc-api` binary on a loopback port, and a
headless Chromium driven through WebDriver whose network reaches nothing but that port."""

import subprocess
from pathlib import Path

import pytest
from selenium import webdriver
from selenium.webdriver.chrome.service import Service

ROOT = Path(__file__).resolve().parents[2]
FMU_DIR = ROOT / "target" / "fmu"

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"

#: Every host name resolves to nothing but the loopback address: the page must need no other.
LOOPBACK_ONLY = "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1"


def build_fmus() -> None:
    """Builds the FMUs the service serves when they are missing."""
    wanted = [FMU_DIR / folder / f"{name}.fmu" for name in ("FtcController", "UavPlant") for folder in ("", "fmi3")]
    if not all(path.is_file() for path in [*wanted, FMU_DIR / "ClosedLoop.ssp"]):
        subprocess.run(["cargo", "run", "--release", "-p", "ftc-fmu"], cwd=ROOT, check=True)


@pytest.fixture(scope="session")
def server_url(start_ftc_api):
    """The service (see `start_ftc_api` in tests/conftest.py) with the FMUs of target/fmu."""
    build_fmus()
    return start_ftc_api("--fmu-dir", str(FMU_DIR))


@pytest.fixture(scope="session")
def downloads(tmp_path_factory) -> Path:
    """Where the browser saves downloads."""
    return tmp_path_factory.mktemp("downloads")


@pytest.fixture(scope="session")
def browser(tmp_path_factory, downloads):
    """Headless Chromium at 1280x800 with a fresh profile, its network limited to the loopback address."""
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for argument in [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--window-size=1280,800",
        f"--user-data-dir={tmp_path_factory.mktemp('chromium-profile')}",
        LOOPBACK_ONLY,
    ]:
        options.add_argument(argument)
    options.add_experimental_option("prefs", {"download.default_directory": str(downloads), "download.prompt_for_download": False})
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    driver.set_script_timeout(30)
    try:
        yield driver
    finally:
        driver.quit()
