#!/usr/bin/env python3
"""The dashboard in a real browser (issue #19): Debian's chromium, driven by chromedriver through
python3-selenium, against `comutar sim --processes --http 0` with two robots (one process each,
a dispatcher process serving the page). Both robots must appear on the map and in the list; a
task submitted from the page's form goes to running, then completed; the survey is cancelled
with its button; the page is saved at 1280x800 and 400x800 into ARTEFACTS.

Usage: dashboard_browser.py COMUTAR SCENARIO DOMAIN ARTEFACTS
"""
import os
import shutil
import sys
import tempfile
import time

from comutar_run import Run

try:
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select, WebDriverWait
except ImportError:
    sys.exit("FAIL: python3-selenium is missing (cmake/install-deps.sh installs it)")

TOKEN = "dashboard-test-token"


def fail(message, run=None):
    print(f"FAIL: {message}")
    if run is not None:
        print("---- the run's log ----")
        print(run.tail())
    sys.exit(1)


def browser():
    for tool in ("chromium", "chromedriver"):
        if shutil.which(tool) is None:
            fail(f"{tool} is missing (cmake/install-deps.sh installs chromium and chromium-driver)")
    options = Options()
    options.binary_location = shutil.which("chromium")
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1280,800"):
        options.add_argument(arg)
    return webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=options)


def wait_for(driver, what, condition, timeout, run):
    try:
        return WebDriverWait(driver, timeout, poll_frequency=0.2).until(lambda d: condition(d))
    except Exception:  # noqa: BLE001 - a timeout, said with what was awaited
        fail(f"{what} within {timeout} s", run)


def task_state(driver, task_id):
    rows = driver.find_elements(By.ID, f"task-{task_id}")
    return rows[0].get_attribute("data-state") if rows else None


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    comutar, scenario, domain, artefacts = sys.argv[1:]
    os.makedirs(artefacts, exist_ok=True)
    work = tempfile.mkdtemp(prefix="comutar_dashboard.")
    run = Run(comutar, scenario, domain, work, "--http-token", TOKEN)
    url = run.url()
    if url is None:
        fail("the run's dispatcher did not say where it serves HTTP within 60 s", run)
    driver = None
    try:
        driver = browser()
        driver.get(url + "/")
        wait_for(driver, "the page connected to the event stream",
                 lambda d: d.find_element(By.ID, "link").text == "live", 20, run)
        for robot in ("r1", "r2"):
            wait_for(driver, f"{robot} on the map", lambda d, r=robot: d.find_elements(By.ID, f"robot-{r}"), 30, run)
            wait_for(driver, f"{robot} in the list", lambda d, r=robot: d.find_elements(By.ID, f"card-{r}"), 5, run)
        obstacles = driver.find_elements(By.CSS_SELECTOR, "#world [data-obstacle]")
        if len(obstacles) != 4:
            fail(f"the world's 4 obstacles on the map, found {len(obstacles)}", run)
        wait_for(driver, "the survey running", lambda d: task_state(d, "survey") == "running", 40, run)
        bars = driver.find_elements(By.CSS_SELECTOR, "#card-r1 .resource")
        if not bars:
            fail("r1's resources as bars", run)
        # The survey's round in the auction panel, its winner's coalition as a graph whose edge
        # is the localization feeding the survey.
        wait_for(driver, "the survey's round with a coalition graph whose localization feeds the survey",
                 lambda d: d.find_elements(By.CSS_SELECTOR, ".round[data-task='survey'] [data-edge$='/survey']"), 20, run)

        # A transport from the form, with the token.
        driver.find_element(By.ID, "token").send_keys(TOKEN)
        wait_for(driver, "the transport kind in the form",
                 lambda d: "transport" in [o.text for o in Select(d.find_element(By.ID, "task-kind")).options], 20, run)
        Select(driver.find_element(By.ID, "task-kind")).select_by_visible_text("transport")
        driver.find_element(By.ID, "task-id").send_keys("from_the_page")
        for name, value in (("producer_x", "-4"), ("producer_y", "2.5"), ("consumer_x", "-2.5"), ("consumer_y", "2.5"),
                            ("trips", "1")):
            field = wait_for(driver, f"the form's {name} field",
                             lambda d, n=name: d.find_elements(By.CSS_SELECTOR, f"#task-params input[name='{n}']"), 5, run)[0]
            field.clear()
            field.send_keys(value)
        driver.find_element(By.ID, "task-submit").click()
        wait_for(driver, "the form saying the task was submitted",
                 lambda d: "from_the_page submitted" in d.find_element(By.ID, "form-result").text, 15, run)
        wait_for(driver, "the submitted task running",
                 lambda d: task_state(d, "from_the_page") in ("running", "completed"), 60, run)
        driver.execute_script("window.scrollTo(0, 0)")
        time.sleep(0.3)
        driver.save_screenshot(os.path.join(artefacts, "dashboard_1280x800.png"))
        wait_for(driver, "the submitted task completed", lambda d: task_state(d, "from_the_page") == "completed", 120, run)
        driver.execute_script("document.getElementById('tasks-panel').scrollIntoView()")
        time.sleep(0.3)
        driver.save_screenshot(os.path.join(artefacts, "dashboard_tasks_auctions.png"))

        # The survey, cancelled with its button.
        driver.execute_script("window.scrollTo(0, document.body.scrollHeight)")
        driver.find_element(By.CSS_SELECTOR, "button.cancel[data-task='survey']").click()
        wait_for(driver, "the survey cancelled", lambda d: task_state(d, "survey") == "cancelled", 30, run)
        driver.set_window_size(400, 800)
        driver.execute_script("window.scrollTo(0, 0)")
        time.sleep(0.5)
        driver.save_screenshot(os.path.join(artefacts, "dashboard_400x800.png"))
        width = driver.execute_script("return document.documentElement.scrollWidth")
        if width > 420:
            fail(f"at 400x800 the page is {width} px wide: it scrolls sideways", run)
        print(f"ok: both robots on the map and in the list, a task submitted from the page completed, the survey "
              f"cancelled; screenshots in {artefacts}")
    finally:
        if driver is not None:
            driver.quit()
        run.stop()
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
