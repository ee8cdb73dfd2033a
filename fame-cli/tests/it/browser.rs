//! The design gallery in headless Chromium, driven over WebDriver (chromedriver) by a small
//! HTTP client: every card shows a thumbnail and a score, a 3D view opens, two picks and
//! "Evolve" through `fame serve` add a generation to the page, and a screenshot is saved.
//!
//! Needs the Debian packages `chromium` and `chromium-driver` (or `FAME_CHROMIUM` and
//! `FAME_CHROMEDRIVER`); without them the test is skipped with a printed reason, except
//! when `FAME_REQUIRE_BROWSER` is set (as `.ci/run` does), where it fails.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{Value, json};

/// A program from `$var`, else found on `PATH` under one of `names`.
fn program(var: &str, names: &[&str]) -> Option<PathBuf> {
    if let Some(path) = std::env::var_os(var) {
        return Some(PathBuf::from(path));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|dir| names.iter().map(move |n| dir.join(n)))
        .find(|p| p.is_file())
}

/// Kills a child process when dropped.
pub(crate) struct Reaper(pub(crate) Child);

impl Drop for Reaper {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A free port on 127.0.0.1 (closed again before it is used: a small race, fine in tests).
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("a free port")
        .port()
}

/// One HTTP/1.1 request with `Connection: close`; returns (status, body).
pub(crate) fn http(
    port: u16,
    method: &str,
    path: &str,
    body: Option<&Value>,
) -> std::io::Result<(u16, String)> {
    let mut stream = TcpStream::connect(("127.0.0.1", port))?;
    stream.set_read_timeout(Some(Duration::from_secs(120)))?;
    let payload = body.map(|b| b.to_string()).unwrap_or_default();
    let mut request = format!(
        "{method} {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nConnection: close\r\nContent-Length: {}\r\n",
        payload.len()
    );
    if body.is_some() {
        request.push_str("Content-Type: application/json; charset=utf-8\r\n");
    }
    request.push_str("\r\n");
    request.push_str(&payload);
    stream.write_all(request.as_bytes())?;
    // Read the head, then exactly the body (servers may keep the connection open).
    let mut raw = Vec::new();
    let mut buf = [0u8; 16384];
    let head_end = loop {
        if let Some(i) = raw.windows(4).position(|w| w == b"\r\n\r\n") {
            break i + 4;
        }
        let n = stream.read(&mut buf)?;
        if n == 0 {
            break raw.len();
        }
        raw.extend_from_slice(&buf[..n]);
    };
    let head = String::from_utf8_lossy(&raw[..head_end]).to_ascii_lowercase();
    let status = head
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let length: Option<usize> = head
        .lines()
        .find_map(|l| l.strip_prefix("content-length:"))
        .and_then(|v| v.trim().parse().ok());
    let chunked = head.contains("transfer-encoding: chunked");
    loop {
        let have = raw.len() - head_end;
        let done = match length {
            Some(n) => have >= n,
            None if chunked => raw[head_end..].ends_with(b"0\r\n\r\n"),
            None => false,
        };
        if done {
            break;
        }
        let n = stream.read(&mut buf)?;
        if n == 0 {
            break;
        }
        raw.extend_from_slice(&buf[..n]);
    }
    let rest = String::from_utf8_lossy(&raw[head_end..]).into_owned();
    let rest = rest.as_str();
    let body = if chunked {
        let mut out = String::new();
        let mut rest = rest;
        while let Some((size, tail)) = rest.split_once("\r\n") {
            let n = usize::from_str_radix(size.trim(), 16).unwrap_or(0);
            if n == 0 || tail.len() < n {
                break;
            }
            out.push_str(&tail[..n]);
            rest = tail[n..].trim_start_matches("\r\n");
        }
        out
    } else {
        rest.to_owned()
    };
    Ok((status, body))
}

/// A WebDriver session.
struct Driver {
    port: u16,
    session: String,
}

impl Driver {
    /// One command; `Err` carries the failure.
    fn try_call(&self, method: &str, path: &str, body: Option<Value>) -> Result<Value, String> {
        let full = format!("/session/{}{path}", self.session);
        let (status, text) = http(self.port, method, &full, body.as_ref())
            .map_err(|e| format!("WebDriver {method} {path}: {e}"))?;
        let value: Value = serde_json::from_str(&text)
            .map_err(|e| format!("WebDriver {method} {path}: {e}: {text}"))?;
        if status != 200 {
            return Err(format!("WebDriver {method} {path}: {status} {text}"));
        }
        Ok(value["value"].clone())
    }

    fn call(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        self.try_call(method, path, body)
            .unwrap_or_else(|e| panic!("{e}"))
    }

    /// Runs `script` (a function body; `arguments` as usual) and returns its value.
    fn js(&self, script: &str) -> Value {
        self.call(
            "POST",
            "/execute/sync",
            Some(json!({"script": script, "args": []})),
        )
    }

    /// Runs an async script: its last argument is the callback.
    fn js_async(&self, script: &str) -> Value {
        self.call(
            "POST",
            "/execute/async",
            Some(json!({"script": script, "args": []})),
        )
    }

    fn click(&self, css: &str) {
        let element = self.call(
            "POST",
            "/element",
            Some(json!({"using": "css selector", "value": css})),
        );
        let id = element
            .as_object()
            .and_then(|o| o.values().next())
            .and_then(Value::as_str)
            .unwrap_or_else(|| panic!("no element {css}: {element}"))
            .to_owned();
        // Centre it first: scrolled to the top edge, the sticky header would take the click.
        self.call(
            "POST",
            "/execute/sync",
            Some(json!({
                "script": "arguments[0].scrollIntoView({block: 'center'});",
                "args": [element],
            })),
        );
        self.call("POST", &format!("/element/{id}/click"), Some(json!({})));
    }

    /// Polls `script` until it returns `true` (errors while the page reloads are retried).
    fn wait_for(&self, what: &str, script: &str, timeout: Duration) {
        let started = Instant::now();
        loop {
            let outcome = self.try_call(
                "POST",
                "/execute/sync",
                Some(json!({"script": script, "args": []})),
            );
            if outcome == Ok(Value::Bool(true)) {
                return;
            }
            assert!(
                started.elapsed() < timeout,
                "timed out after {timeout:?} waiting for {what}: last {outcome:?}"
            );
            std::thread::sleep(Duration::from_millis(200));
        }
    }

    fn screenshot(&self, path: &Path) {
        let data = self.call("GET", "/screenshot", None);
        let bytes = decode_base64(data.as_str().expect("base64 PNG"));
        assert!(bytes.starts_with(b"\x89PNG"), "a PNG screenshot");
        std::fs::write(path, bytes).expect("the screenshot is written");
    }
}

impl Drop for Driver {
    fn drop(&mut self) {
        let _ = http(
            self.port,
            "DELETE",
            &format!("/session/{}", self.session),
            None,
        );
    }
}

fn decode_base64(text: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => Some(c - b'A'),
        b'a'..=b'z' => Some(c - b'a' + 26),
        b'0'..=b'9' => Some(c - b'0' + 52),
        b'+' => Some(62),
        b'/' => Some(63),
        _ => None,
    };
    let digits: Vec<u8> = text.bytes().filter_map(value).collect();
    let mut out = Vec::with_capacity(digits.len() * 3 / 4);
    for chunk in digits.chunks(4) {
        let n = chunk
            .iter()
            .enumerate()
            .fold(0u32, |n, (i, &d)| n | (u32::from(d) << (18 - 6 * i)));
        for i in 0..chunk.len().saturating_sub(1) {
            out.push((n >> (16 - 8 * i)) as u8);
        }
    }
    out
}

/// Starts `fame serve RUN --port 0 --simplified` and returns it with its URL.
pub(crate) fn serve(run: &Path) -> (Reaper, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_fame"))
        .args([
            "serve",
            run.to_str().unwrap(),
            "--port",
            "0",
            "--simplified",
        ])
        .current_dir(crate::root())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("fame serve starts");
    let stdout = child.stdout.take().expect("piped stdout");
    let reaper = Reaper(child);
    let mut line = String::new();
    BufReader::new(stdout)
        .read_line(&mut line)
        .expect("fame serve prints its address");
    let url = line
        .split_whitespace()
        .find(|w| w.starts_with("http://127.0.0.1:"))
        .unwrap_or_else(|| panic!("no address in {line:?}"))
        .to_owned();
    (reaper, url)
}

#[test]
fn the_gallery_in_headless_chromium_picks_parents_and_evolves() {
    let (Some(chromium), Some(chromedriver)) = (
        program(
            "FAME_CHROMIUM",
            &["chromium", "chromium-browser", "google-chrome"],
        ),
        program("FAME_CHROMEDRIVER", &["chromedriver"]),
    ) else {
        let reason =
            "chromium or chromedriver not found (apt-get install chromium chromium-driver)";
        assert!(
            std::env::var_os("FAME_REQUIRE_BROWSER").is_none(),
            "FAME_REQUIRE_BROWSER is set: {reason}"
        );
        eprintln!("skipping the browser test: {reason}");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("browser-run");
    let (code, out, err) = crate::fame(&[
        "evolve",
        "mixed4",
        "-o",
        run.to_str().unwrap(),
        "--generations",
        "1",
        "--max-offspring",
        "64",
        "--simplified",
        "--paper-filters",
    ]);
    assert_eq!(code, 0, "{out}{err}");
    let (_server, url) = serve(&run);

    let port = free_port();
    let _chromedriver = Reaper(
        Command::new(&chromedriver)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromedriver starts"),
    );
    let started = Instant::now();
    while !matches!(http(port, "GET", "/status", None), Ok((200, _))) {
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "chromedriver does not answer"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    let profile = dir.path().join("chromium-profile");
    let capabilities = json!({"capabilities": {"alwaysMatch": {
        "browserName": "chrome",
        "goog:chromeOptions": {
            "binary": chromium,
            "args": ["--headless=new", "--no-sandbox", "--disable-dev-shm-usage",
                     "--window-size=1400,1000", "--enable-unsafe-swiftshader",
                     "--use-angle=swiftshader", "--hide-scrollbars",
                     format!("--user-data-dir={}", profile.display())]
        }
    }}});
    let (status, text) =
        http(port, "POST", "/session", Some(&capabilities)).expect("a WebDriver session");
    assert_eq!(status, 200, "{text}");
    let session: Value = serde_json::from_str(&text).unwrap();
    let driver = Driver {
        port,
        session: session["value"]["sessionId"]
            .as_str()
            .expect("a session id")
            .to_owned(),
    };
    driver.call(
        "POST",
        "/timeouts",
        Some(json!({"script": 60_000, "pageLoad": 60_000})),
    );
    driver.call("POST", "/url", Some(json!({ "url": url })));

    // Every card (all shown) has a thumbnail that decodes and a score.
    driver.js("document.querySelectorAll('.gen-head button').forEach(b => b.textContent.startsWith('Show all') && b.click()); return true;");
    let cards = driver.js_async(
        "const done = arguments[arguments.length - 1];
         const cards = [...document.querySelectorAll('.card')];
         Promise.all(cards.map(c => new Promise(ok => {
           const img = c.querySelector('.thumb img');
           if (!img) return ok({id: c.id, width: 0});
           const probe = new Image();
           probe.onload = () => ok({id: c.id, width: probe.naturalWidth,
             score: c.dataset.generation === '0' || !!c.querySelector('.score')});
           probe.onerror = () => ok({id: c.id, width: 0});
           probe.src = img.src;
         }))).then(done);",
    );
    let cards = cards.as_array().expect("a list of cards");
    let record: Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap();
    let offspring = record["generations"][0]["offspring"]
        .as_array()
        .unwrap()
        .len();
    assert!(offspring >= 2, "the run has {offspring} offspring");
    assert_eq!(
        cards.len(),
        offspring + 4,
        "every shape has a card: {cards:?}"
    );
    for card in cards {
        assert_eq!(card["width"], 256, "thumbnail of {card}");
        assert_eq!(card["score"], true, "score of {card}");
    }

    // One 3D view.
    driver.click("#card-1-0 .thumb img");
    driver.wait_for(
        "the 3D view",
        "const mv = document.querySelector('#viewer-stage model-viewer');
         return !document.getElementById('viewer').hidden && !!mv && mv.loaded === true;",
        Duration::from_secs(60),
    );
    // The header wraps beside the open 3D view: the Require chips keep rows of several chips
    // (squeezed, they used to stack one per line), and the filter bar stays below the header
    // when the page is scrolled (both stick to the top).
    let layout = driver.js("window.scrollTo(0, 600);
         const top = document.querySelector('.top').getBoundingClientRect();
         const bar = document.querySelector('.toolbar').getBoundingClientRect();
         const chips = [...document.querySelectorAll('#constraints .chip')];
         const rows = new Set(chips.map(c => Math.round(c.getBoundingClientRect().top))).size;
         const scrolled = window.scrollY;
         window.scrollTo(0, 0);
         return { chips: chips.length, rows, gap: bar.top - top.bottom, scrolled };");
    let chips = layout["chips"].as_u64().unwrap_or(0);
    let rows = layout["rows"].as_u64().unwrap_or(u64::MAX);
    assert!(chips >= 6, "the Require chips: {layout}");
    assert!(layout["scrolled"].as_f64().unwrap_or(0.0) > 0.0, "{layout}");
    assert!(
        rows <= 3,
        "the Require chips stack beside the 3D view: {layout}"
    );
    assert!(
        layout["gap"].as_f64().unwrap_or(-1e9) >= -1.0,
        "the header covers the filter bar: {layout}"
    );
    driver.click("#viewer-close");

    // Two picks, then "Evolve" through fame serve: generation 2 appears. The first is ticked,
    // the second comes from the address (#picks=G-r1,r2, as the file:// page's "Open in fame
    // serve" link hands them over) after a reload.
    driver.click("#card-1-0 .pick input");
    let hash = driver.js("return location.hash;");
    assert_eq!(hash, json!("#picks=1-0"), "a pick is kept in the address");
    driver.js("history.replaceState(null, '', '#picks=1-0,1'); setTimeout(() => location.reload(), 0); return true;");
    driver.wait_for(
        "two picks restored from the address",
        "const a = document.querySelector('#card-1-0 .pick input');
         const b = document.querySelector('#card-1-1 .pick input');
         return !!a && !!b && a.checked && b.checked;",
        Duration::from_secs(30),
    );
    driver.wait_for(
        "the evolve button",
        "const b = document.getElementById('evolve'); return !b.hidden && !b.disabled;",
        Duration::from_secs(5),
    );
    driver.click("#evolve");
    driver.wait_for(
        "generation 2 in the page",
        "return !!document.getElementById('generation-2') && document.querySelectorAll('#generation-2 .card').length > 0;",
        Duration::from_secs(300),
    );
    let record: Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap();
    assert_eq!(record["generations"][0]["selected"], json!([0, 1]));
    assert_eq!(record["generations"].as_array().unwrap().len(), 2);

    // Lineage: every offspring card shows its two parents' thumbnails and what came in; the
    // 3D view of a generation-2 offspring colours its parts by parent and shows its family
    // tree back to the initial population.
    let lineage = driver.js(
        "return [...document.querySelectorAll('#generation-2 .card')].map(c => ({
           thumbs: c.querySelectorAll('.parents .parent-thumb img').length,
           donor: c.querySelectorAll('.parents .parent-thumb.donor').length,
           took: (c.querySelector('.parents .took') || {}).textContent || ''}));",
    );
    for card in lineage.as_array().unwrap() {
        assert_eq!(card["thumbs"], 2, "{card}");
        assert_eq!(card["donor"], 1, "{card}");
        assert!(!card["took"].as_str().unwrap().is_empty(), "{card}");
    }
    driver.click("#card-2-0 .thumb img");
    driver.wait_for(
        "the 3D view coloured by parent",
        "const mv = document.querySelector('#viewer-stage model-viewer');
         return !!mv && mv.dataset.coloured === 'parents' && mv.src.startsWith('blob:') && mv.loaded === true;",
        Duration::from_secs(60),
    );
    let tree = driver.js(
        "const t = document.querySelector('#viewer-details .tree.root');
         return {nodes: t.querySelectorAll('.tree-node').length,
                 initial: [...t.querySelectorAll('.tree-node')].filter(n => n.textContent.includes('initial population')).length,
                 donors: t.querySelectorAll('.role.donor').length};",
    );
    // An offspring of generation 2, its two parents of generation 1, and theirs.
    assert!(tree["nodes"].as_u64().unwrap() >= 7, "{tree}");
    assert!(tree["initial"].as_u64().unwrap() >= 4, "{tree}");
    assert!(tree["donors"].as_u64().unwrap() >= 3, "{tree}");
    let shots = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("browser");
    std::fs::create_dir_all(&shots).unwrap();
    driver.screenshot(&shots.join("lineage.png"));
    // The functional spaces: listed in the details, and drawn over the shape (still
    // coloured by parent) as translucent boxes, one per listed region.
    let listed =
        driver.js("return document.querySelectorAll('#viewer-details .spaces-list li').length;");
    assert!(listed.as_u64().unwrap() > 0, "spaces listed: {listed}");
    driver.click("#show-spaces");
    driver.wait_for(
        "the functional spaces drawn",
        "const mv = document.querySelector('#viewer-stage model-viewer');
         return !!mv && Number(mv.dataset.spaces || 0) > 0 && mv.dataset.coloured === 'parents'
           && mv.src.startsWith('blob:') && mv.loaded === true;",
        Duration::from_secs(60),
    );
    driver.screenshot(&shots.join("spaces.png"));
    driver.click("#show-spaces");
    driver.wait_for(
        "the spaces hidden again",
        "const mv = document.querySelector('#viewer-stage model-viewer');
         return !!mv && !mv.dataset.spaces && mv.dataset.coloured === 'parents' && mv.loaded === true;",
        Duration::from_secs(60),
    );
    driver.js(
        "window.__coloured = document.querySelector('#viewer-stage model-viewer').src; return true;",
    );
    driver.click("#viewer-close");
    // Closing the view releases the recoloured copy: its blob URL no longer loads.
    driver.js("window.__released = null;
         fetch(window.__coloured).then(() => { window.__released = false; },
                                       () => { window.__released = true; });
         return true;");
    driver.wait_for(
        "the recoloured GLB released",
        "return window.__released !== null;",
        Duration::from_secs(30),
    );
    assert_eq!(driver.js("return window.__released;"), json!(true));

    cancel_a_long_generation(&driver, &run, 2);

    // The paper's designer at generation 3: picks from generation 2, then the constraint
    // chips beside "Evolve" require storage and rolling (those of the two the picks carry).
    let picked = driver.js(
        "const gen = JSON.parse(document.getElementById('fame-data').textContent).generations[2];
         const want = ['storage', 'rolling'];
         let best = null;
         for (const a of gen.cards) for (const b of gen.cards) {
           if (a.rank >= b.rank) continue;
           const have = want.filter(l => (a.labels || []).includes(l) || (b.labels || []).includes(l));
           if (!best || have.length > best.have.length) best = {ranks: [a.rank, b.rank], have};
         }
         return best;",
    );
    let ranks: Vec<u64> = picked["ranks"]
        .as_array()
        .expect("two cards of generation 2")
        .iter()
        .map(|r| r.as_u64().unwrap())
        .collect();
    // In label order, as the chips, the selection and run.json list them.
    let mut wanted: Vec<String> = picked["have"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.as_str().unwrap().to_owned())
        .collect();
    wanted.sort();
    assert!(
        !wanted.is_empty(),
        "no two offspring of generation 2 carry storage or rolling: {picked}"
    );
    driver.js("document.querySelectorAll('.gen-head button').forEach(b => b.textContent.startsWith('Show all') && b.click()); return true;");
    for rank in &ranks {
        driver.click(&format!("#card-2-{rank} .pick input"));
    }
    for label in &wanted {
        driver.click(&format!("#constraints .chip[data-label='{label}']"));
    }
    let on = driver.js(
        "return [...document.querySelectorAll('#constraints .chip.on')].map(c => c.dataset.label);",
    );
    assert_eq!(on, json!(wanted), "the chips are on");
    driver.click("#evolve");
    driver.wait_for(
        "generation 3 in the page",
        "return !!document.getElementById('generation-3') && document.querySelectorAll('#generation-3 .card').length > 0;",
        Duration::from_secs(300),
    );
    let record: Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap();
    let third = &record["generations"][2];
    assert_eq!(third["settings"]["user_labels"], json!(wanted));
    assert_eq!(
        record["generations"][1]["selected"],
        json!(ranks),
        "the picks are the parents"
    );
    let made = third["offspring"].as_array().unwrap();
    assert!(!made.is_empty());
    for o in made {
        let shape = fame_geom::io::read_glb(&run.join(o["file"].as_str().unwrap())).unwrap();
        let labels = shape.labels();
        for label in &wanted {
            assert!(
                labels.iter().any(|l| l == label.as_str()),
                "{} lacks {label}",
                o["name"]
            );
        }
    }
    // The page shows what generation 3 required.
    let shown = driver.js(
        "return [...document.querySelectorAll('#generation-3 .gen-head .requires .chip')].map(c => c.textContent);",
    );
    assert_eq!(shown, json!(wanted));
    driver.js("window.scrollTo(0, 0); return true;");
    let shot = shots.join("gallery.png");
    driver.screenshot(&shot);
    eprintln!("screenshot: {}", shot.display());
}

/// Picks four cards of the newest generation (`newest`) and evolves them with no constraint
/// and no offspring cap: a long generation, which streams its progress (crossovers, then
/// scores) to the page and is cancelled from it, leaving the run as it was.
fn cancel_a_long_generation(driver: &Driver, run: &Path, newest: usize) {
    let mut record: Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap();
    // No offspring cap from the next generation on (the server reads run.json's settings at
    // each step).
    record["config"]["max_offspring"] = json!(1_000_000);
    std::fs::write(run.join("run.json"), record.to_string()).unwrap();
    let before = std::fs::read(run.join("run.json")).unwrap();
    driver.js("location.reload(); return true;");
    driver.wait_for(
        "the newest generation's cards after the reload",
        &format!("return document.querySelectorAll('#generation-{newest} .card .pick input').length >= 2;"),
        Duration::from_secs(30),
    );
    driver.js("document.querySelectorAll('.gen-head button').forEach(b => b.textContent.startsWith('Show all') && b.click()); return true;");
    let cards = driver.js(&format!(
        "return [...document.querySelectorAll('#generation-{newest} .card')].map(c => c.id);"
    ));
    let cards = cards.as_array().unwrap();
    assert!(
        cards.len() >= 4,
        "generation {newest} has {} cards",
        cards.len()
    );
    for card in cards.iter().take(cards.len().min(4)) {
        driver.click(&format!("#{} .pick input", card.as_str().unwrap()));
    }
    // No constraint: every exchange of the picks runs, long enough for its progress to be
    // seen.
    driver.js(
        "document.querySelectorAll('#constraints .chip.on').forEach(c => c.click()); return true;",
    );
    assert_eq!(
        driver.js("return document.querySelectorAll('#constraints .chip.on').length;"),
        json!(0)
    );
    driver.click("#evolve");
    driver.wait_for(
        "crossovers or scores counted in the page",
        "const t = document.getElementById('busy-text').textContent;
         const m = t.match(/(?:crossovers|scoring) (\\d+) \\/ (\\d+)/);
         return !document.getElementById('busy').hidden && !!m && +m[1] > 0 && +m[1] < +m[2];",
        Duration::from_secs(120),
    );
    driver.click("#cancel");
    driver.wait_for(
        "the cancellation in the page",
        "const t = document.getElementById('toast');
         return document.getElementById('busy').hidden && !t.hidden && t.textContent.includes('cancelled');",
        Duration::from_secs(120),
    );
    assert_eq!(
        std::fs::read(run.join("run.json")).unwrap(),
        before,
        "a cancelled generation leaves run.json as it was"
    );
    assert!(
        !run.join(format!("gen-{:03}", newest + 1)).exists(),
        "nothing of generation {} is written",
        newest + 1
    );
    // The picks are the page's to clear.
    driver.click("#clear-picks");
    assert_eq!(
        driver.js("return document.querySelectorAll('.card .pick input:checked').length;"),
        json!(0)
    );
}
