"""Debian's Chromium, headless, through Selenium, started as this machine needs it: no sandbox
(root), no GPU, no background networking (the closed network refuses its connections), a fresh
profile. Shared by the browser tests (tests/browser/) and bench/view_latency.py."""
import shutil

from selenium import webdriver
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service


def available():
    return bool(shutil.which("chromium") and shutil.which("chromedriver"))


def headless_chromium(profile, width=1400, height=1000, network_log=False):
    """network_log: keep Chromium's performance log, whose Network events name every request
    (requested_urls reads them)."""
    o = Options()
    if network_log:
        o.set_capability("goog:loggingPrefs", {"performance": "ALL"})
    o.binary_location = shutil.which("chromium")
    for flag in ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage",
                 f"--user-data-dir={profile}", f"--window-size={width},{height}"]:
        o.add_argument(flag)
    return webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=o)


def requested_urls(driver):
    """The URLs the browser requested since the last call (needs network_log=True)."""
    import json
    urls = []
    for entry in driver.get_log("performance"):
        message = json.loads(entry["message"])["message"]
        if message.get("method") == "Network.requestWillBeSent":
            urls.append(message["params"]["request"]["url"])
    return urls
