"""End-to-end tests of the explorer page at `/` in a real headless Chromium against the real
service: run, compare, campaigns, downloads, errors beside their field, narrow window, and
no request leaving the service's origin. A screenshot of each state goes to artifacts/."""

import json
import math
import urllib.error
import xml.etree.ElementTree as ET
import urllib.request
from pathlib import Path

import pytest
from selenium.common.exceptions import TimeoutException
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import Select, WebDriverWait

ARTIFACTS = Path(__file__).resolve().parent / "artifacts"
TIMEOUT = 60


@pytest.fixture
def page(browser, server_url):
    """The page freshly loaded with its presets; afterwards, every resource it fetched came from the service."""
    browser.set_window_size(1280, 800)
    browser.get(server_url + "/")
    wait_for(browser, lambda d: d.find_element(By.ID, "step").get_attribute("value") == "0.001")
    yield browser
    assert_only_own_origin(browser, server_url)


def wait_for(driver, condition, timeout=TIMEOUT):
    try:
        return WebDriverWait(driver, timeout, poll_frequency=0.1).until(condition)
    except TimeoutException:
        pytest.fail(f"timed out; the status says: {status(driver)!r}")


def by_id(driver, element_id):
    return driver.find_element(By.ID, element_id)


def status(driver) -> str:
    return by_id(driver, "status").text


def screenshot(driver, name, element_id=None):
    if element_id:
        driver.execute_script("arguments[0].scrollIntoView({block: 'start'})", by_id(driver, element_id))
    ARTIFACTS.mkdir(exist_ok=True)
    driver.save_screenshot(str(ARTIFACTS / f"{name}.png"))


def act(driver, button_id, expected_status, press=lambda button: button.click()):
    """Presses a button, waits for the work it starts (the status ends with "…" meanwhile), checks the status."""
    driver.execute_script("document.getElementById('status').textContent = ''")
    press(by_id(driver, button_id))
    wait_for(driver, lambda d: status(d) != "" and not status(d).endswith("…"))
    assert status(driver).startswith(expected_status), status(driver)


def set_value(driver, element_id, value):
    element = by_id(driver, element_id)
    element.clear()
    element.send_keys(str(value))


def metric(driver, table_id, name) -> float:
    return float(driver.find_element(By.CSS_SELECTOR, f'#{table_id} td[data-metric="{name}"]').get_attribute("data-value"))


def figure_loaded(driver, element_id) -> bool:
    return driver.execute_script(
        "const img = document.getElementById(arguments[0]);"
        "return img.src.startsWith('blob:') && img.complete && img.naturalWidth > 0;",
        element_id,
    )


def assert_only_own_origin(driver, server_url):
    """Every resource the page fetched (performance entries) is on the service's origin or a blob: of it."""
    names = driver.execute_script("return performance.getEntriesByType('resource').map(e => e.name)")
    foreign = [n for n in names if not (n.startswith(server_url + "/") or n.startswith("blob:" + server_url + "/"))]
    assert not foreign, f"requests left the origin: {foreign}"
    violations = [entry["message"] for entry in driver.get_log("browser") if "Content Security Policy" in entry["message"]]
    assert not violations, violations


def run_and_wait_for_figures(driver, expected_status="Run completed"):
    act(driver, "run", expected_status)
    for figure in ("tracking", "estimates", "controls"):
        wait_for(driver, lambda d, f=figure: figure_loaded(d, f"figure-{f}"))


def test_the_page_is_served_embedded_with_its_headers(server_url):
    with urllib.request.urlopen(server_url + "/") as response:
        assert response.headers["content-type"] == "text/html; charset=utf-8"
        assert response.headers["cache-control"] == "no-cache"
        assert "default-src 'none'" in response.headers["content-security-policy"]
        etag = response.headers["etag"]
        html = response.read().decode()
    assert "/explorer/explorer.js" in html and "http:" not in html and "https:" not in html
    request = urllib.request.Request(server_url + "/explorer/explorer.js", headers={"If-None-Match": etag})
    with urllib.request.urlopen(request) as response:
        assert response.headers["content-type"] == "text/javascript; charset=utf-8"
    request = urllib.request.Request(server_url + "/", headers={"If-None-Match": etag})
    with pytest.raises(urllib.error.HTTPError) as not_modified:
        urllib.request.urlopen(request)
    assert not_modified.value.code == 304


def test_load_shows_the_paper_preset_with_labelled_controls(page):
    options = [o.text for o in by_id(page, "preset").find_elements(By.TAG_NAME, "option")]
    assert options[0] == "paper" and "nominal" in options and "robust" in options
    assert float(by_id(page, "chi-amplitude").get_attribute("value")) == pytest.approx(30)
    assert float(by_id(page, "gamma-amplitude").get_attribute("value")) == pytest.approx(5)
    assert by_id(page, "fault-n-shape").get_attribute("value") == "step"
    assert by_id(page, "fault-T-shape").get_attribute("value") == "ramp"
    assert json.loads(by_id(page, "scenario-json").get_attribute("value"))["preset"] == "paper"
    unlabelled = page.execute_script(
        "return [...document.querySelectorAll('input, select, textarea')].filter(e => e.labels.length === 0).map(e => e.id)"
    )
    assert unlabelled == []
    assert status(page) == "Preset paper loaded."
    screenshot(page, "01-loaded")


def test_run_of_the_paper_shows_figures_and_metrics(page):
    run_and_wait_for_figures(page)
    rms_chi = metric(page, "tracking-metrics", "rms_error.chi")
    assert 0.003 < rms_chi < 0.004, f"RMS e_chi {rms_chi} deg"
    assert metric(page, "tracking-metrics", "rms_error.V") < 0.002
    assert metric(page, "tracking-metrics", "rms_error.gamma") < 0.001
    shown = page.find_element(By.CSS_SELECTOR, '#tracking-metrics td[data-metric="rms_error.chi"]').text
    assert shown.startswith("0.0035"), shown
    for actuator, sigma in (("T", 1.0), ("n", 0.6), ("mu", 0.8)):
        assert metric(page, "estimate-metrics", f"sigma_hat_final.{actuator}") == pytest.approx(sigma, abs=0.02)
    assert 0 < metric(page, "estimate-metrics", "sigma_convergence.n") < 5
    assert "Completed: FTC controller" in by_id(page, "run-outcome").text
    screenshot(page, "02-paper-run", "run-section")


def test_a_stronger_thrust_fault_changes_the_numbers_and_a_step_diverges(page):
    run_and_wait_for_figures(page)
    before = metric(page, "tracking-metrics", "rms_error.V")
    set_value(page, "fault-T-magnitude", 0.3)
    scenario = json.loads(by_id(page, "scenario-json").get_attribute("value"))
    assert scenario["faults"]["T"] == {"points": [[0, 1], [10, 1], [30, 0.3]]}, "the ramp of the paper to 0.3, without its recovery"
    run_and_wait_for_figures(page)
    after = metric(page, "tracking-metrics", "rms_error.V")
    assert after != pytest.approx(before, rel=0.05), (before, after)
    assert metric(page, "estimate-metrics", "sigma_hat_final.T") == pytest.approx(0.3, abs=0.02)
    screenshot(page, "03-thrust-fault", "run-section")
    Select(by_id(page, "fault-T-shape")).select_by_value("step")
    assert not by_id(page, "fault-T-ramp").is_enabled()
    run_and_wait_for_figures(page, "Run diverged at t = ")
    outcome = by_id(page, "run-outcome")
    assert "diverged" in outcome.get_attribute("class").split()
    assert outcome.text.startswith("Diverged at t = 10."), outcome.text
    screenshot(page, "04-diverged", "run-section")


def test_compare_by_keyboard_overlays_the_baseline_with_ratios(page):
    page.execute_script("document.getElementById('run').focus()")
    page.switch_to.active_element.send_keys(Keys.TAB)
    assert page.switch_to.active_element.get_attribute("id") == "compare"
    act(page, "compare", "Comparison done", press=lambda button: button.send_keys(Keys.ENTER))
    wait_for(page, lambda d: figure_loaded(d, "figure-comparison"))
    assert metric(page, "ratios", "ratios.rms_error.chi") > 100
    assert metric(page, "ratios", "baseline.rms_error.chi") > 2
    assert metric(page, "ratios", "ftc.rms_error.chi") == pytest.approx(metric(page, "ratios", "baseline.rms_error.chi") / metric(page, "ratios", "ratios.rms_error.chi"), rel=1e-6)
    screenshot(page, "05-compare", "compare-section")


def start_campaign(driver, samples, expected_total):
    Select(by_id(driver, "vary-0")).select_by_value("T-magnitude")
    set_value(driver, "samples", samples)
    act(driver, "campaign-start", "Campaign ")
    assert f"{expected_total} cases" in status(driver)


def test_a_small_campaign_runs_to_100_percent_and_opens_a_case(page):
    start_campaign(page, 4, 4)
    wait_for(page, lambda d: by_id(d, "campaign-status").text == "completed: 4 / 4 cases (100 %)")
    assert page.execute_script("return document.getElementById('campaign-progress').value") == 4
    wait_for(page, lambda d: figure_loaded(d, "figure-campaign"))
    rows = page.find_elements(By.CSS_SELECTOR, "#worst-cases tbody tr")
    assert len(rows) == 4
    screenshot(page, "06-campaign-completed", "campaign-section")
    parameter = float(rows[0].find_elements(By.TAG_NAME, "td")[1].text.split("= ")[1])
    rows[0].find_element(By.TAG_NAME, "button").click()
    wait_for(page, lambda d: status(d).startswith("Run completed"))
    assert float(by_id(page, "fault-T-magnitude").get_attribute("value")) == pytest.approx(parameter, rel=0.01)
    assert metric(page, "estimate-metrics", "sigma_hat_final.T") == pytest.approx(1.0, abs=0.02), "the paper's thrust recovers at 50 s"
    screenshot(page, "07-campaign-case", "run-section")


def test_a_large_campaign_can_be_cancelled(page):
    start_campaign(page, 400, 400)
    wait_for(page, lambda d: page.execute_script("return document.getElementById('campaign-progress').value") > 0)
    by_id(page, "campaign-cancel").click()
    wait_for(page, lambda d: by_id(d, "campaign-status").text.startswith("cancelled: "))
    done = page.execute_script("return document.getElementById('campaign-progress').value")
    assert 0 < done < 400
    wait_for(page, lambda d: status(d).startswith("Campaign cancelled"))
    screenshot(page, "08-campaign-cancelled", "campaign-section")


def test_an_invalid_step_is_shown_beside_the_step_field(page):
    set_value(page, "step", -0.001)
    by_id(page, "step").send_keys(Keys.ENTER)
    error = wait_for(page, lambda d: d.find_element(By.ID, "error-step"))
    assert "/step" in error.text and "must be a finite number > 0" in error.text
    field = page.find_element(By.CSS_SELECTOR, ".field:has(> #step)")
    assert field.find_element(By.CLASS_NAME, "field-error") == error
    step = by_id(page, "step")
    assert step.get_attribute("aria-invalid") == "true"
    assert "error-step" in step.get_attribute("aria-describedby")
    assert page.switch_to.active_element == step
    screenshot(page, "09-invalid-step")
    set_value(page, "step", 0.001)
    run_and_wait_for_figures(page)
    assert page.find_elements(By.CLASS_NAME, "field-error") == []


def test_dopri5_gives_the_paper_figures_and_its_tolerance_errors_beside_the_field(page):
    Select(by_id(page, "solver")).select_by_value("dopri5")
    scenario = json.loads(by_id(page, "scenario-json").get_attribute("value"))
    assert scenario["solver"] == "dopri5" and scenario["rtol"] == 1e-6
    run_and_wait_for_figures(page)
    rms_chi = metric(page, "tracking-metrics", "rms_error.chi")
    assert 0.003 < rms_chi < 0.004, f"RMS e_chi {rms_chi} deg"
    assert metric(page, "estimate-metrics", "sigma_hat_final.n") == pytest.approx(0.6, abs=0.02)
    set_value(page, "rtol", 2)
    by_id(page, "rtol").send_keys(Keys.ENTER)
    error = wait_for(page, lambda d: d.find_element(By.ID, "error-rtol"))
    assert "/rtol" in error.text, error.text
    screenshot(page, "10-dopri5-rtol")


def test_the_solver_menu_lists_every_solver_of_the_schema_and_hochost4_flies_the_paper(page, server_url):
    with urllib.request.urlopen(server_url + "/openapi.json") as response:
        schema = json.load(response)
    solvers = schema["components"]["schemas"]["Solver"]["enum"]
    menu = [o.get_attribute("value") for o in Select(by_id(page, "solver")).options]
    assert menu == solvers
    Select(by_id(page, "solver")).select_by_value("hochost4")
    scenario = json.loads(by_id(page, "scenario-json").get_attribute("value"))
    assert scenario["solver"] == "hochost4"
    run_and_wait_for_figures(page)
    rms_chi = metric(page, "tracking-metrics", "rms_error.chi")
    assert 0.003 < rms_chi < 0.004, f"RMS e_chi {rms_chi} deg"


def type_json(driver, document):
    driver.execute_script(
        "const text = document.getElementById('scenario-json'); text.value = arguments[0]; text.dispatchEvent(new Event('input'))",
        json.dumps(document),
    )


def test_the_advanced_json_is_merged_over_its_preset_and_its_errors_shown_beside_it(page):
    by_id(page, "advanced").find_element(By.TAG_NAME, "summary").click()
    type_json(page, {"preset": "nominal", "duration": 20})
    run_and_wait_for_figures(page)
    assert by_id(page, "duration").get_attribute("value") == "20"
    assert by_id(page, "fault-T-shape").get_attribute("value") == "none"
    assert metric(page, "estimate-metrics", "sigma_hat_final.T") == pytest.approx(1.0, abs=0.02)
    type_json(page, {"plant": {"nope": 1}})
    act(page, "run", "Invalid scenario at /plant/nope")
    error = by_id(page, "error-scenario-json")
    assert "unknown field" in error.text
    screenshot(page, "10-json-error", "advanced")


def test_downloads(page, downloads, server_url):
    by_id(page, "download-scenario").click()
    act(page, "download-csv", "result.csv downloaded")
    wait_for(page, lambda d: (downloads / "result.csv").is_file() and (downloads / "scenario.json").is_file())
    assert json.loads((downloads / "scenario.json").read_text())["step"] == 0.001
    header = (downloads / "result.csv").read_text().splitlines()[0]
    assert header.startswith('"time","V"')
    sizes = page.execute_async_script(
        "const done = arguments[arguments.length - 1];"
        "Promise.all(['fmu-controller', 'fmu-plant', 'fmu3-controller', 'fmu3-plant', 'fmu-closed-loop'].map(id => fetch(document.getElementById(id).href).then(r => r.ok ? r.blob() : null)))"
        ".then(blobs => done(blobs.map(b => b && b.size)));"
    )
    assert all(size and size > 1000 for size in sizes), sizes
    assert by_id(page, "fmu-controller").get_attribute("href") == server_url + "/v1/fmus/FtcController"
    assert by_id(page, "fmu3-plant").get_attribute("href") == server_url + "/v1/fmus/UavPlant?fmi_version=3"
    assert by_id(page, "fmu-closed-loop").get_attribute("href") == server_url + "/v1/fmus/ClosedLoop"
    assert sizes[4] > sizes[0], "the SSP holds both FMUs"


def test_a_narrow_window_stacks_without_horizontal_scrolling(page):
    page.set_window_size(420, 900)
    run_and_wait_for_figures(page)
    overflow = page.execute_script("return document.documentElement.scrollWidth - document.documentElement.clientWidth")
    assert overflow <= 0
    form, results = (by_id(page, i).rect for i in ("scenario-form", "run-section"))
    assert results["y"] >= form["y"] + form["height"], "the results come below the form"
    screenshot(page, "11-narrow")
    screenshot(page, "12-narrow-run", "run-section")


def test_the_reduced_benchmark_shows_each_design_s_scorecard(page):
    for design in ("baseline", "paper"):
        page.find_element(By.CSS_SELECTOR, f'#benchmark-designs input[value="{design}"]').click()
    # Every value the progress bar takes, as the run's events move it.
    page.execute_script(
        "window.seenProgress = [];"
        "const bar = document.getElementById('benchmark-progress');"
        "new MutationObserver(() => window.seenProgress.push([bar.value, bar.max]))"
        ".observe(document.getElementById('benchmark-status'), {childList: true, characterData: true, subtree: true});"
    )
    act(page, "benchmark-start", "Benchmark ")
    wait_for(page, lambda d: by_id(d, "benchmark-status").text == "completed: 17 / 17 flights (100 %)")
    wait_for(page, lambda d: "Benchmark completed" in status(d))
    seen = page.execute_script("return window.seenProgress")
    done = [value for value, total in seen]
    assert all(total == 17 for _, total in seen) and done == sorted(done) and done[-1] == 17, seen
    assert len(set(done)) >= 3, f"the bar moves with the flights, not only at the end: {seen}"
    entries = page.execute_script("return performance.getEntriesByType('resource').map(e => e.name)")
    assert any(e.endswith("/events") and "/v1/benchmarks/" in e for e in entries), entries
    table = by_id(page, "benchmark-robust")
    assert table.find_element(By.TAG_NAME, "caption").text == "robust: 70.6 % of 17 flights successful, 12 of 17 cases passed"
    rows = {r.find_element(By.TAG_NAME, "th").text: [c.text for c in r.find_elements(By.TAG_NAME, "td")] for r in table.find_elements(By.CSS_SELECTOR, "tbody tr")}
    assert list(rows)[:3] == ["nominal", "paper", "abrupt-T"] and len(rows) == 17
    # The paper's scenario: every flight successful, its three faults flagged within half a second.
    assert rows["paper"][0] == "100 % of 1" and rows["paper"][5] == "3/3, 0.499", rows["paper"]
    assert rows["severe"][0] == "0 % of 1"
    chi = float(table.find_element(By.CSS_SELECTOR, 'tbody tr:nth-child(2) td[data-metric="rms_error.chi"]').get_attribute("data-value"))
    assert 0.005 < chi < 0.012, chi
    assert not page.find_elements(By.ID, "benchmark-baseline")
    screenshot(page, "09-benchmark", "benchmark-section")

    # The run is listed among the past runs; after a reload its scorecard opens from the list.
    newest = page.find_elements(By.CSS_SELECTOR, "#benchmark-runs tbody tr")[0]
    assert [c.text for c in newest.find_elements(By.TAG_NAME, "td")][:2] == ["completed", "17 / 17"]
    page.refresh()
    wait_for(page, lambda d: d.find_elements(By.CSS_SELECTOR, "#benchmark-runs tbody tr button"))
    assert by_id(page, "benchmark-results").get_attribute("hidden") is not None
    page.find_element(By.CSS_SELECTOR, "#benchmark-runs tbody tr:first-child button").click()
    wait_for(page, lambda d: d.find_elements(By.ID, "benchmark-robust"))
    caption = by_id(page, "benchmark-robust").find_element(By.TAG_NAME, "caption").text
    assert caption == "robust: 70.6 % of 17 flights successful, 12 of 17 cases passed", caption


def test_a_benchmark_without_a_design_is_refused_beside_the_designs(page):
    for box in page.find_elements(By.CSS_SELECTOR, '#benchmark-designs input[name="design"]'):
        box.click()
    by_id(page, "benchmark-start").click()
    wait_for(page, lambda d: d.find_elements(By.CSS_SELECTOR, "#benchmark-designs .field-error"))
    error = page.find_element(By.CSS_SELECTOR, "#benchmark-designs .field-error").text
    assert "at least one design" in error, error
    assert by_id(page, "benchmark-status").text == "not started"


def post(server_url, path, document):
    """POSTs a JSON document to the service; answers the body's bytes."""
    request = urllib.request.Request(server_url + path, data=json.dumps(document).encode(), headers={"content-type": "application/json"})
    with urllib.request.urlopen(request) as response:
        return response.read()


def figure_svg(driver, server_url, figure):
    """The SVG the page shows as `figure-{figure}`: the page's CSP keeps its blob: URL from
    being read back, so the figure of the scenario it posted (its JSON view) is asked for
    again, and its size checked against the response the page received for that image."""
    assert figure_loaded(driver, f"figure-{figure}")
    scenario = json.loads(by_id(driver, "scenario-json").get_attribute("value"))
    svg = post(server_url, f"/v1/plots?figure={figure}", scenario)
    sizes = driver.execute_script(
        "return performance.getEntriesByType('resource').filter(e => e.name.endsWith('/v1/plots?figure=' + arguments[0])).map(e => e.decodedBodySize)",
        figure,
    )
    assert sizes and sizes[-1] == len(svg), (sizes, len(svg))
    return svg.decode()


class Drawn:
    """A figure read back as XML: polylines by stroke colour, filled rectangles by fill, and
    per panel (top first) the pixel maps fitted to its numeric tick labels: time -> x px,
    y px -> value, and the y px of the panel's row of time labels."""

    def __init__(self, svg):
        root = ET.fromstring(svg)
        tag = lambda e: e.tag.rsplit("}", 1)[-1]
        self.lines, self.rects, texts = [], [], []
        for e in root.iter():
            if tag(e) == "polyline":
                points = [tuple(map(float, p.split(","))) for p in e.get("points").split()]
                self.lines.append((e.get("stroke"), points))
            elif tag(e) == "rect" and e.get("fill", "none") != "none":
                self.rects.append((e.get("fill"), *(float(e.get(a)) for a in ("x", "y", "width", "height"))))
            elif tag(e) == "text":
                texts.append((float(e.get("x")), float(e.get("y")), e.get("text-anchor", ""), "".join(e.itertext()).strip()))
        self.texts = [t[3] for t in texts]
        numeric = []
        for x, y, anchor, text in texts:
            try:
                numeric.append((x, y, anchor, float(text)))
            except ValueError:
                pass
        rows = {}
        for x, y, anchor, value in numeric:
            if anchor == "middle":
                rows.setdefault(round(y), []).append((value, x))
        self.rows = sorted(rows)
        self.panels, above = [], -1e9
        for row in self.rows:
            times = sorted(rows[row])
            values = sorted((y, v) for x, y, anchor, v in numeric if anchor == "end" and above < y < row)
            self.panels.append((self.fit(times), self.fit(values), above, row))
            above = row

    @staticmethod
    def fit(points):
        (x0, y0), (x1, y1) = points[0], points[-1]
        b = (y1 - y0) / (x1 - x0)
        return lambda x: y0 + b * (x - x0)

    def bands(self, fill):
        """Filled rectangles of this colour taller than a legend sample: (x from, x to, y top)."""
        return sorted(((x, x + w, y) for f, x, y, w, h in self.rects if f == fill and h > 30), key=lambda b: (b[2], b[0]))

    def points(self, stroke, panel):
        """Every point of the polylines of this colour inside panel `panel`."""
        _, _, top, bottom = self.panels[panel]
        return [p for s, line in self.lines if s == stroke for p in line if top < p[1] < bottom]


def spans(time, flag):
    """The spans over which a 0/1 signal is up: from its first sample at 1 to the next at 0."""
    out, since = [], None
    for t, f in zip(time, flag):
        if since is None and f > 0.5:
            since = t
        elif since is not None and f < 0.5:
            out.append((since, t))
            since = None
    return out + ([(since, time[-1])] if since is not None else [])


FLAG_FILL, GOVERNED_STROKE = "#FF7F0E", "#E377C2"


def test_the_governed_preset_draws_the_flags_and_the_governed_reference(page, server_url):
    Select(by_id(page, "preset")).select_by_value("robust-governed")
    wait_for(page, lambda d: status(d) == "Preset robust-governed loaded.")
    assert by_id(page, "governor").is_selected()
    assert "reference governor" in by_id(page, "preset-hint").text
    run_and_wait_for_figures(page)
    # The same run as the figures, every 10 ms, from the service.
    scenario = json.loads(by_id(page, "scenario-json").get_attribute("value"))
    result = json.loads(post(server_url, "/v1/simulations", {**scenario, "output_interval": 0.01}))
    time, signals = result["time"], result["signals"]

    # Each actuator's panel has one band per span its fault flag is up, to a pixel.
    estimates = Drawn(figure_svg(page, server_url, "estimates"))
    assert "fault flag up" in estimates.texts
    bands = estimates.bands(FLAG_FILL)
    expected = []
    for i, (actuator, onset) in enumerate((("T", 10.0), ("n", 20.0), ("mu", 30.0))):
        up = spans(time, signals[f"fault_{actuator}"])
        assert len(up) == 1 and onset < up[0][0] < onset + 2.0, (actuator, up)
        x = estimates.panels[i][0]
        expected += [(x(a), x(b)) for a, b in up]
    assert len(bands) == len(expected), (bands, expected)
    for (left, right, _), (want_left, want_right) in zip(bands, expected):
        assert abs(left - want_left) <= 1.5 and abs(right - want_right) <= 1.5, (bands, expected)
    flagged = {a: metric(page, "estimate-metrics", f"fdi.{a}") for a in ("T", "n", "mu")}
    assert all(0 < dt < 2.0 for dt in flagged.values()), flagged

    # The chi panel's governed reference lies on r_gov_chi (deg), not on the mission's r_chi.
    tracking = Drawn(figure_svg(page, server_url, "tracking"))
    assert "governed reference r_gov" in tracking.texts and "reference input r" in tracking.texts
    x_of, value_of, _, _ = tracking.panels[2]
    seconds = lambda x: (x - x_of(0.0)) / (x_of(60.0) - x_of(0.0)) * 60.0
    pixel = 60.0 / (x_of(60.0) - x_of(0.0))

    def on(name, x, y):
        near = [math.degrees(v) for t, v in zip(time, signals[name]) if abs(t - seconds(x)) <= 1.5 * pixel]
        # Two pixels: the drawing rounds to whole pixels, the axis fitted to the labels is within one.
        tolerance = 2 * abs(value_of(y) - value_of(y + 1.0))
        return min(near) - tolerance <= value_of(y) <= max(near) + tolerance

    points = tracking.points(GOVERNED_STROKE, 2)
    assert len(points) > 100, len(points)
    off = [(seconds(x), value_of(y)) for x, y in points if not on("r_gov_chi", x, y)]
    assert not off, f"{len(off)} points off r_gov_chi, e.g. {off[:5]}"
    assert sum(not on("r_chi", x, y) for x, y in points) > len(points) / 4, "the governed reference is the mission's"
    price = by_id(page, "mission-price")
    assert price.is_displayed() and float(price.get_attribute("data-rms")) > 2.0, price.text
    screenshot(page, "13-governed", "run-section")

    # The paper's run draws no governed reference, and says no price.
    Select(by_id(page, "preset")).select_by_value("paper")
    wait_for(page, lambda d: status(d) == "Preset paper loaded.")
    assert not by_id(page, "governor").is_selected()
    run_and_wait_for_figures(page)
    assert Drawn(figure_svg(page, server_url, "tracking")).points(GOVERNED_STROKE, 2) == []
    assert not by_id(page, "mission-price").is_displayed()


def test_the_other_fault_kinds_are_edited_in_the_scenario(page):
    Select(by_id(page, "preset")).select_by_value("robust")
    wait_for(page, lambda d: status(d) == "Preset robust loaded.")
    set_value(page, "stuck-n", 12.5)
    set_value(page, "bias-mu", 2)
    set_value(page, "sensor-bias-V", -1.5)
    by_id(page, "governor").click()
    scenario = json.loads(by_id(page, "scenario-json").get_attribute("value"))
    assert scenario["actuator_faults"]["n"]["stuck_at"] == 12.5
    assert scenario["actuator_faults"]["mu"]["bias"]["constant"] == pytest.approx(math.radians(2), rel=1e-12)
    assert scenario["sensor_faults"]["V"]["bias"] == {"constant": -1.5}
    assert scenario["gains"]["governor"] is True
    for field in ("stuck-n", "bias-mu"):
        by_id(page, field).clear()
        by_id(page, field).send_keys(Keys.TAB)
    by_id(page, "governor").click()
    scenario = json.loads(by_id(page, "scenario-json").get_attribute("value"))
    assert scenario["actuator_faults"]["n"]["stuck_at"] is None and scenario["actuator_faults"]["mu"]["bias"] is None
    # The sensor bias is felt: the controller tracks the measurement, so the true V sits 1.5 m/s above.
    run_and_wait_for_figures(page)
    assert metric(page, "tracking-metrics", "rms_error.V") > 1.0
    set_value(page, "stuck-n", -1)
    act(page, "run", "Invalid scenario at /actuator_faults/n/stuck_at")
    assert by_id(page, "stuck-n").get_attribute("aria-invalid") == "true"
