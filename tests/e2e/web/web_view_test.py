#!/usr/bin/env python3
"""e2e: the gateway's web view in a real headless browser against the real network on loopback.

Starts, with a DDS domain id of its own and a temp folder: ldst-positioning (with
--include-references 1, so the page sees reference sightings), ldst-calibration, ldst-gateway
(gRPC and HTTPS on 127.0.0.1, free ports, TLS from a test certificate made by
deploy/security/make-grpc-certs.sh, a token file with an operator and a viewer), creates the
scenario's reference points through the gRPC API (ldstctl), and plays the simulated tracker
(ldst-ingest --source sim, the short condition-12 scenario). Then, with Debian's chromium +
chromedriver through python3-selenium (headless; chromium trusts exactly the test server's key,
--ignore-certificate-errors-spki-list, since the test CA is in no trust store):
  * the page is served over HTTPS (location.protocol https:, a secure context), and the
    feed is opened with a ticket: of the URLs chromium requested (its network log), the feed's
    are /api/v1/events?ticket=..., and no URL holds a token;
  * viewer: the page shows the role and no run button; a POST with the viewer's token -> 403,
    without a token -> 401 (the same calls the page makes);
  * operator: the tracker, every reference point and the target markers appear (counted in the
    DOM); a target's popup shows lat/lon/height/sigma equal to the gRPC API's (ldstctl positions
    query) for the same observation_sequence;
  * a calibration run started from the page (button, confirmation dialog) reaches SUCCEEDED, its
    progress bar takes at least two values before 1, the tracker's calibration version grows and
    the target markers turn "current calibration", and every reference point's residual plot
    counts sightings both before the calibration and after it;
  * calibration health: no "degraded" row in the tracker panel while the calibrated session
    plays on; a second session with the LDS knocked by 0.25 deg shows one, with the calibration
    service's reason;
  * the browser console has no errors; a screenshot goes to --out-dir (web-view.png);
  * 1 kHz: a second tracker plays a 1000 Hz scenario; the page must take the positions in
    (at least 500/s), spend under half its time in its handlers, and draw at most 5 times a
    second per target.
Prints "1 passed, 0 failed" or "FAIL: ..." (exit 1). Every process started is stopped.
"""

import argparse
import base64
import hashlib
import json
import os
import re
import ssl
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from api_e2e_test import (Network, fail, log, loopback_only, reserve_domain,  # noqa: E402
                          watchdog)

try:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
except ImportError as error:
    fail(f"python module '{error.name}' is missing: install Debian's python3-selenium")

class WebNetwork(Network):
    """Network, where both simulated trackers (ingest, ingest-1khz) may end by themselves."""

    def check_running(self):
        for name, proc in self.procs.items():
            code = proc.poll()
            if code is not None and not name.startswith("ingest"):
                fail(f"{name} exited early with {code}; log {self.logs[name]}:\n{self.tail(name)}")


OPERATOR, VIEWER = "operator-token-0001", "viewer-token-00001"  # >= 16 characters


def wait_for(what, predicate, seconds, network, step=0.2):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        network.check_running()
        value = predicate()
        if value:
            return value
        time.sleep(step)
    fail(f"timed out after {seconds} s waiting for {what}")


TLS = {}  # "context": the ssl context trusting the test CA (start_network)


def http(url, token=None, method="GET", body=None):
    request = urllib.request.Request(url, method=method, data=body)
    if token:
        request.add_header("Authorization", "Bearer " + token)
    if body is not None:
        request.add_header("Content-Type", "application/json")
    try:
        with urllib.request.urlopen(request, timeout=10, context=TLS["context"]) as response:
            return response.status, json.loads(response.read() or b"{}")
    except urllib.error.HTTPError as error:
        return error.code, json.loads(error.read() or b"{}")


def start_network(args, network, work):
    domain_args = ["--domain", str(network.domain), "--log-level", "info"]
    # One access policy for gRPC and HTTP: the gateway config's tokens file (chmod 600).
    tokens = os.path.join(work, "tokens")
    with open(os.open(tokens, os.O_WRONLY | os.O_CREAT, 0o600), "w") as f:
        f.write(f"# test identities: TOKEN IDENTITY ROLE\n{OPERATOR} alice operator\n"
                f"{VIEWER} bob viewer\n")
    # TLS for gRPC and the page from the same files (a test CA made here).
    certs = os.path.join(work, "certs")
    subprocess.run(["bash", args.certs_script, certs, "operator"], check=True,
                   capture_output=True, timeout=60)
    args.ca_cert = f"{certs}/ca.crt"
    TLS["context"] = ssl.create_default_context(cafile=args.ca_cert)
    TLS["spki"] = spki_sha256(f"{certs}/server.crt")
    with open(os.path.join(work, "gateway.json"), "w") as f:
        json.dump({"access": {"tokens_file": tokens},
                   "tls": {"cert_file": f"{certs}/server.crt",
                           "key_file": f"{certs}/server.key"}}, f)
    with open(os.open(os.path.join(work, "operator.token"), os.O_WRONLY | os.O_CREAT, 0o600),
              "w") as f:
        f.write(OPERATOR + "\n")
    network.start("positioning", [args.positioning, *domain_args, "--include-references", "1"])
    network.start("calibration", [args.calibration, *domain_args, "--db", f"{work}/cal.db"])
    gateway = network.start("gateway", [args.gateway, "--config", f"{work}/gateway.json",
                                        *domain_args, "--db", f"{work}/gw.db",
                                        "--listen", "127.0.0.1:0", "--http-listen", "127.0.0.1:0",
                                        "--http-root", args.web_root], capture_stdout=True)
    grpc_line = gateway.stdout.readline().strip()
    web_line = gateway.stdout.readline().strip()
    if not grpc_line.startswith("listening on 127.0.0.1:") or not web_line.startswith(
            "web page: https://"):
        fail(f"gateway printed {grpc_line!r} / {web_line!r}; log:\n{network.tail('gateway')}")
    return grpc_line.split(" ")[-1], web_line.split(" ")[-1].rstrip("/")


def ldstctl(args, server, *argv):
    """ldstctl as the operator (the gRPC API checks the same tokens as the page)."""
    out = subprocess.run([args.ldstctl, *argv, "--server", server, "--token-file", args.token_file,
                          "--ca-cert", args.ca_cert],
                         capture_output=True, text=True, timeout=30)
    if out.returncode != 0:
        fail(f"ldstctl {' '.join(argv)}: exit {out.returncode}: {out.stderr}")
    return out.stdout


def json_items(text, member):
    """ldstctl --format json: one document (a list, or an object holding `member`) or one
    object a line."""
    try:
        doc = json.loads(text)
        return doc.get(member, [doc]) if isinstance(doc, dict) else doc
    except json.JSONDecodeError:
        return [json.loads(line) for line in text.splitlines() if line.strip()]


def spki_sha256(cert):
    """base64 SHA-256 of the certificate's public key (chromium's SPKI pin)."""
    key = subprocess.run(["openssl", "x509", "-in", cert, "-noout", "-pubkey"], check=True,
                         capture_output=True).stdout
    der = subprocess.run(["openssl", "pkey", "-pubin", "-outform", "der"], input=key, check=True,
                         capture_output=True).stdout
    return base64.b64encode(hashlib.sha256(der).digest()).decode()


def browser(width, height):
    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 f"--window-size={width},{height}", "--no-proxy-server",
                 f"--ignore-certificate-errors-spki-list={TLS['spki']}"):
        options.add_argument(flag)
    # "performance": chromium's network events, to see the URLs the page requests.
    options.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)


def count(driver, css):
    return len(driver.find_elements(By.CSS_SELECTOR, css))


def check_viewer(driver, base, network):
    driver.get(f"{base}/#token={VIEWER}")
    wait_for("the viewer's identity", lambda: driver.find_element(By.ID, "identity").text, 20, network)
    role = driver.find_element(By.ID, "identity").get_attribute("data-role")
    if role != "viewer":
        fail(f"the page says role {role!r}, expected viewer")
    if driver.find_element(By.ID, "start-run").is_displayed():
        fail("the viewer sees the run button")
    body = json.dumps({"model": "ATTITUDE_MODEL_PAPER", "collect": {"count": 10}}).encode()
    url = f"{base}/api/v1/trackers/tracker-1/calibrationRuns"
    status, reply = http(url, VIEWER, "POST", body)
    if status != 403 or reply.get("code") != "PERMISSION_DENIED":
        fail(f"viewer POST: {status} {reply}, expected 403 PERMISSION_DENIED")
    status, reply = http(url, None, "POST", body)
    if status != 401:
        fail(f"POST without a token: {status} {reply}, expected 401")
    log(f"viewer: no run button, POST refused (403 with the viewer's token, 401 without)")


def check_popup(driver, args, server, base, network):
    """Opens the first target's popup; compares it with the gRPC API's position."""
    driver.execute_script("document.querySelector('.target-marker').dispatchEvent("
                          "new MouseEvent('click', {bubbles: true}))")
    table = wait_for("a position popup", lambda: driver.find_elements(By.CSS_SELECTOR,
                     ".position-popup"), 10, network)[0]
    sequence = int(table.get_attribute("data-observation-sequence"))
    shown = {cls: float(table.find_element(By.CSS_SELECTOR, "." + cls).get_attribute("data-value"))
             for cls in ("pop-lat", "pop-lon", "pop-height", "pop-sigma-east", "pop-sigma-north",
                         "pop-sigma-up")}

    def stored():
        text = ldstctl(args, server, "positions", "query", "--tracker", "tracker-1", "--all",
                       "--end", "now+24h", "--page-size", "1000", "--format", "json")
        for p in json_items(text, "target_positions"):
            if int(p.get("observation_sequence", 0)) == sequence and p.get("target_id"):
                return p
        return None

    p = wait_for(f"position {sequence} in the gRPC API", stored, 10, network, step=0.5)
    grpc_values = {"pop-lat": p["lat_deg"], "pop-lon": p["lon_deg"], "pop-height": p["height_m"],
                   "pop-sigma-east": p["sigma_east_m"], "pop-sigma-north": p["sigma_north_m"],
                   "pop-sigma-up": p["sigma_up_m"]}
    for key, value in grpc_values.items():
        if shown[key] != float(value):
            fail(f"popup {key} = {shown[key]!r}, the gRPC API says {value!r} (sequence {sequence})")
    # The JSON API mirrors the gRPC method (same handler, in-process): same numbers; a bad
    # query parameter is a 400 naming it.
    status, page = http(f"{base}/api/v1/trackers/tracker-1/positions?page_size=1000"
                        "&end_time=2100-01-01T00:00:00Z", OPERATOR)
    same = [q for q in page.get("target_positions", [])
            if int(q["observation_sequence"]) == sequence and q.get("target_id")]
    if status != 200 or not same or any(same[0][k] != p[k] for k in ("lat_deg", "lon_deg",
                                                                     "height_m", "sigma_east_m")):
        fail(f"JSON API positions: {status}, position {sequence}: {same[:1]} vs gRPC {p}")
    status, reply = http(f"{base}/api/v1/trackers/tracker-1/positions?bogus=1", OPERATOR)
    if status != 400 or "bogus" not in reply.get("message", ""):
        fail(f"a bad query parameter gave {status} {reply}, expected 400 naming it")
    log(f"popup of position {sequence}: lat {shown['pop-lat']}, lon {shown['pop-lon']}, "
        f"sigma E/N/U {shown['pop-sigma-east']}/{shown['pop-sigma-north']}/{shown['pop-sigma-up']}"
        " = the gRPC API's")
    driver.execute_script("map.closePopup()")


def check_run(driver, network):
    """Starts a run from the page; watches its progress bar, the version and the colours."""
    # The panels are re-rendered as the feed updates them: read them in one script each.
    read_version = "return Number(document.querySelector('.cal-version').dataset.version)"
    version_before = driver.execute_script(read_version)
    driver.find_element(By.ID, "start-run").click()
    driver.find_element(By.ID, "run-count").clear()
    driver.find_element(By.ID, "run-count").send_keys("20")
    driver.find_element(By.ID, "confirm-run").click()
    fractions, state, deadline = [], None, time.monotonic() + 45
    while state != "SUCCEEDED":
        network.check_running()
        if time.monotonic() > deadline:
            fail(f"the run did not reach SUCCEEDED in 45 s (last state {state}, bar {fractions})")
        run = driver.execute_script(
            "const r = document.querySelector('#runs .run'); return r && [r.dataset.state, "
            "Number(r.querySelector('.run-progress').dataset.fraction), r.textContent]")
        if run:
            state, fraction, text = run
            if not fractions or fractions[-1] != fraction:
                fractions.append(fraction)
            if state == "FAILED":
                fail(f"the run FAILED: {' '.join(text.split())}")
        time.sleep(0.1)
    moving = [f for f in fractions if f < 1.0]
    if len(set(moving)) < 2 or fractions[-1] != 1.0:
        fail(f"the progress bar did not move: {fractions}")
    log(f"run SUCCEEDED; progress bar took {fractions}")
    version = wait_for("a newer calibration version in the tracker panel", lambda: (
        lambda v: v if v > version_before else None)(driver.execute_script(read_version)), 15,
        network)
    current = wait_for("target markers in the current calibration's colour",
                       lambda: count(driver, ".target-marker.cal-current"), 20, network)
    log(f"calibration version {version_before} -> {version}; {current} target marker(s) "
        "coloured 'current calibration'")


def check_residuals(driver, network):
    """Each reference point's residual plot shows its sightings before the calibration and after
    it (positions of reference sightings, positioning's include_references): both counts > 0."""
    read = ("return [...document.querySelectorAll('#residuals text')].map((t) => t.textContent)"
            ".filter((t) => t.startsWith('before '))")

    def both():
        labels = driver.execute_script(read)
        counts = [re.match(r"before (\d+) · after (\d+)", t) for t in labels]
        if labels and all(m and int(m[1]) > 0 and int(m[2]) > 0 for m in counts):
            return labels
        return None
    labels = wait_for("sightings before and after the calibration in every residual plot", both,
                      20, network)
    log(f"residual plots: {'; '.join(labels)}")


def check_knock(driver, args, network, domain_args, work):
    """Calibration health: no degraded row while the calibrated session plays on; a session with
    the LDS knocked by 0.25 deg (alpha) after it makes the tracker panel show one."""
    panel_rows = "return [...document.querySelectorAll('.tracker-panel tr.degraded')]" \
                 ".map((r) => r.textContent)"
    wait_for("the calibrated session to end", lambda: network.procs["ingest"].poll() is not None,
             45, network)
    if driver.execute_script(panel_rows):
        fail(f"degraded before the knock: {driver.execute_script(panel_rows)}")
    with open(args.scenario) as f:
        scenario = json.load(f)
    scenario["name"] = "paper12-knocked"
    scenario["duration_s"] = 20
    scenario["errors"]["alpha_rad"] += 0.25 * 3.141592653589793 / 180
    knocked = os.path.join(work, "scenario-knocked.json")
    with open(knocked, "w") as f:
        json.dump(scenario, f)
    network.start("ingest-knocked", [args.ingest, *domain_args, "--tracker", "tracker-1",
                                     "--source", "sim", "--scenario", knocked, "--seed", "2",
                                     "--speed", "1", "--exit-when-done"])
    rows = wait_for("a degraded row in the tracker panel after the knock",
                    lambda: driver.execute_script(panel_rows) or None, 30, network)
    if "calibration: calibration health" not in rows[0]:
        fail(f"the degraded row does not give the calibration service's reason: {rows}")
    log(f"after the knock the tracker panel says: {' '.join(rows[0].split())}")


def check_tls_and_ticket(driver):
    """The page came over HTTPS and opened its feed with a ticket, never a token in a URL."""
    protocol, secure = driver.execute_script("return [location.protocol, window.isSecureContext]")
    urls = []
    for entry in driver.get_log("performance"):
        message = json.loads(entry["message"])["message"]
        if message.get("method") == "Network.requestWillBeSent":
            urls.append(message["params"]["request"]["url"])
    if protocol != "https:" or not secure:
        fail(f"the page is not served over HTTPS: {protocol}, secure context {secure}")
    feeds = [u for u in urls if "/api/v1/events?" in u]
    if not feeds or not all("ticket=" in u for u in feeds):
        fail(f"the page's feed URLs {feeds}: expected /api/v1/events?ticket=...")
    tokens = [u for u in urls if "access_token" in u or OPERATOR in u or VIEWER in u]
    if tokens:
        fail(f"the page put a token in a URL: {tokens}")
    log(f"page over {protocol} (secure context); feed opened {len(feeds)} time(s) with a ticket, "
        f"no token in any of its {len(urls)} URLs")


def check_console(driver):
    errors = [e for e in driver.get_log("browser") if e.get("level") == "SEVERE"]
    if errors:
        fail(f"browser console errors: {errors}")


def check_1khz(driver, args, network, domain_args, base):
    """A second tracker at 1000 positions/s: the page keeps up and stays responsive."""
    network.start("ingest-1khz", [args.ingest, *domain_args, "--tracker", "tracker-fast",
                                  "--source", "sim", "--scenario", args.fast_scenario, "--seed", "2",
                                  "--speed", "1", "--exit-when-done"])
    wait_for("positions of tracker-fast on the page", lambda: driver.execute_script(
        "return Object.keys(S.targets).some(k => k.startsWith('trackers/tracker-fast'))"), 20,
        network)
    before = driver.execute_script(
        "S.lagMaxMs = 0; return [S.received, S.drawn, performance.now(), S.busyMs]")
    worst_ms = 0.0
    for _ in range(10):
        t0 = time.monotonic()
        driver.execute_async_script("const done = arguments[0]; setTimeout(done, 0)")
        worst_ms = max(worst_ms, (time.monotonic() - t0) * 1000)
        time.sleep(0.4)
    after = driver.execute_script(
        "return [S.received, S.drawn, performance.now(), S.dropped, S.lagMaxMs, S.busyMs]")
    seconds = (after[2] - before[2]) / 1000
    rate = (after[0] - before[0]) / seconds
    draws = (after[1] - before[1]) / seconds
    busy = (after[5] - before[3]) / (after[2] - before[2])
    targets = driver.execute_script("return Object.keys(S.targets).length")
    log(f"1 kHz: page took {rate:.0f} positions/s, drew {draws:.1f} marker updates/s for "
        f"{targets} targets, its handlers busy {100 * busy:.1f} % of the time, timer lag <= "
        f"{after[4]:.0f} ms, worst webdriver round trip {worst_ms:.0f} ms, feed dropped {after[3]}")
    if rate < 500:
        fail(f"the page took only {rate:.0f} positions/s of a 1000 Hz stream")
    # Keeping up is the page's own cost: its handlers must take under half the wall time. (Timer
    # lag and webdriver round trips are printed, not bounded: on a loaded 2-core machine they
    # measure the scheduler as much as the page.)
    if busy > 0.5:
        fail(f"the page's handlers took {100 * busy:.0f} % of the time at 1 kHz: it falls behind")
    if draws > 5.5 * targets:
        fail(f"the page drew {draws:.1f} updates/s for {targets} targets (thinning is 5/s each)")
    status, metrics = http(f"{base}/api/v1/trackers/tracker-fast", OPERATOR)
    if status != 200 or int(metrics.get("target_positions_stored", 0)) == 0:
        fail(f"GetTracker tracker-fast through the JSON API: {status} {metrics}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for name in ("ldst", "ldstctl", "ingest", "positioning", "calibration", "gateway", "web-root",
                 "scenario", "fast-scenario", "out-dir", "certs-script"):
        parser.add_argument("--" + name, required=True)
    args = parser.parse_args()
    watchdog(140)  # ctest TIMEOUT 150
    here = os.path.dirname(os.path.abspath(__file__))
    loopback_only(os.path.join(here, "..", "..", "..", "deploy", "cyclonedds", "loopback.xml"))
    os.makedirs(args.out_dir, exist_ok=True)
    work = tempfile.mkdtemp(prefix="ldst-web-test-")
    args.token_file = os.path.join(work, "operator.token")  # written by start_network
    domain, _lock = reserve_domain()
    network = WebNetwork(work, domain)
    driver = None
    try:
        server, base = start_network(args, network, work)
        log(f"gRPC {server}, page {base}/, DDS domain {domain}, work {work}")
        subprocess.run([args.ldst, "simulate", "--scenario", args.scenario, "--seed", "1", "--out",
                        f"{work}/sim"], check=True, capture_output=True, timeout=60)
        ldstctl(args, server, "health", "check", "--wait", "20s")
        ldstctl(args, server, "reference-points", "create", "--from-csv",
                f"{work}/sim/references.csv", "--skip-existing")
        refs = len(open(f"{work}/sim/references.csv").read().strip().splitlines()) - 1
        domain_args = ["--domain", str(domain), "--log-level", "info"]
        driver = browser(1366, 860)  # first: chromium may take a while to start on a busy host
        check_viewer(driver, base, network)
        network.start("ingest", [args.ingest, *domain_args, "--tracker", "tracker-1", "--source",
                                 "sim", "--scenario", args.scenario, "--seed", "1", "--speed", "1",
                                 "--exit-when-done"])
        driver.get(f"{base}/?as=operator#token={OPERATOR}")  # a new document, not a hash change
        wait_for("the operator's run button", lambda: driver.find_element(
            By.ID, "start-run").is_displayed(), 20, network)
        wait_for("the tracker, the reference points and a target on the map", lambda: (
            count(driver, ".tracker-marker") >= 1 and count(driver, ".ref-marker") == refs and
            count(driver, ".target-marker") >= 1), 30, network)
        check_tls_and_ticket(driver)
        log(f"DOM: {count(driver, '.tracker-marker')} tracker, {count(driver, '.ref-marker')} "
            f"reference points, {count(driver, '.target-marker')} target marker(s)")
        check_popup(driver, args, server, base, network)
        check_run(driver, network)
        check_residuals(driver, network)
        check_knock(driver, args, network, domain_args, work)
        time.sleep(1.0)  # the residual plot and error-vs-range picture take the run's data
        shot = os.path.join(args.out_dir, "web-view.png")
        driver.save_screenshot(shot)
        log(f"screenshot: {shot}")
        check_1khz(driver, args, network, domain_args, base)
        driver.set_window_size(820, 1180)  # a tablet in portrait: one column
        time.sleep(0.5)
        if driver.execute_script("return getComputedStyle(document.querySelector('main'))"
                                 ".gridTemplateColumns.split(' ').length") != 1:
            fail("the tablet layout is not one column")
        driver.save_screenshot(os.path.join(args.out_dir, "web-view-tablet.png"))
        check_console(driver)
    finally:
        if driver is not None:
            driver.quit()
        codes = network.stop_all()
        log(f"exit codes: {codes}")
    bad = {n: c for n, c in codes.items() if c != 0 and not n.startswith("ingest")}
    if bad:
        fail(f"processes did not exit cleanly: {bad}")
    print("1 passed, 0 failed")


if __name__ == "__main__":
    main()
