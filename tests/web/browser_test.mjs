// The web build in a real browser: Debian's Chromium, headless, driven by playwright-core.
//
//   node tests/web/browser_test.mjs            (after `scripts/web build`; see .ci/run)
//
// Environment: NHSIM_BIN, the native nhsim the page's numbers and timings are compared with
// (default target/release/nhsim, which `scripts/web test` builds; a debug one makes the speed
// ratios meaningless, and the test says so); CHROMIUM
// (default /usr/bin/chromium); NHSIM_WEB_WEBGPU=1, WebGPU (--enable-unsafe-webgpu: SwiftShader's
// adapter) instead of the WebGL2 fallback; NHSIM_WEB_OUT, where the screenshots go (default
// target/web-test).
//
// It checks that the page loads with no console error and draws (pixel statistics of a
// screenshot), that a link's `set=` overrides and window.nhsim.set / .scene give the numbers
// native `nhsim run` gives with the same overrides (to 1e-9), that the scene picker and the hook
// switch scenes, that a drag on the canvas changes the run (and its link runs natively the
// same), that a saved scene loads back, that every shipped scene runs as natively and draws,
// that "Save frame" and "Record GIF" download a PNG and a GIF; it saves screenshots and prints the
// figures: first frame after load, re-simulation against native, the wasm's size.

import { chromium } from "playwright-core";
import { execFileSync, spawnSync } from "node:child_process";
import { createServer } from "node:http";
import { mkdtempSync, mkdirSync, readFileSync, statSync, writeFileSync, rmSync } from "node:fs";
import { gzipSync } from "node:zlib";
import { tmpdir } from "node:os";
import { extname, join, resolve } from "node:path";

const root = resolve(new URL("../..", import.meta.url).pathname);
const dist = join(root, "web/dist");
const nativeBin = process.env.NHSIM_BIN || join(root, "target/release/nhsim");
const outDir = process.env.NHSIM_WEB_OUT || join(root, "target/web-test");
mkdirSync(outDir, { recursive: true });

let failures = 0;
let passes = 0;
const check = (ok, what, detail = "") => {
  if (ok) {
    passes++;
    console.log(`ok    ${what}`);
  } else {
    failures++;
    console.log(`FAIL  ${what}${detail ? `: ${detail}` : ""}`);
  }
};

// ---- a static server for web/dist ----
const types = { ".html": "text/html", ".js": "text/javascript", ".wasm": "application/wasm" };
const server = createServer((req, res) => {
  const path = decodeURIComponent(new URL(req.url, "http://x").pathname);
  const file = join(dist, path === "/" ? "index.html" : path);
  if (!file.startsWith(dist)) { res.writeHead(403).end(); return; }
  try {
    const body = readFileSync(file);
    res.writeHead(200, { "content-type": types[extname(file)] || "application/octet-stream" }).end(body);
  } catch {
    res.writeHead(404).end();
  }
});
await new Promise((r) => server.listen(0, "127.0.0.1", r));
const base = `http://127.0.0.1:${server.address().port}/`;

// ---- native runs ----
const nativeRun = (bin, args, env = {}) =>
  execFileSync(bin, ["run", ...args, "--json", "-"], { env: { ...process.env, ...env }, encoding: "utf8", stdio: ["ignore", "pipe", "pipe"] });
const native = (scene, overrides = []) =>
  JSON.parse(nativeRun(nativeBin, [scene, ...overrides.flatMap((o) => ["--set", o])]));
const nativeLink = (link) => JSON.parse(nativeRun(nativeBin, ["--link", link]));

/** The largest difference between two JSON values (numbers to 1e-9, relative above 1). */
function difference(a, b, path = "") {
  if (typeof a === "number" && typeof b === "number") {
    const d = Math.abs(a - b) / Math.max(1, Math.abs(a), Math.abs(b));
    return d <= 1e-9 ? null : `${path}: ${a} vs ${b}`;
  }
  if (Array.isArray(a) && Array.isArray(b)) {
    if (a.length !== b.length) return `${path}: length ${a.length} vs ${b.length}`;
    for (let i = 0; i < a.length; i++) { const d = difference(a[i], b[i], `${path}[${i}]`); if (d) return d; }
    return null;
  }
  if (a && b && typeof a === "object" && typeof b === "object") {
    const keys = new Set([...Object.keys(a), ...Object.keys(b)]);
    for (const k of keys) { if (k === "scene") continue; const d = difference(a[k], b[k], `${path}.${k}`); if (d) return d; }
    return null;
  }
  return a === b ? null : `${path}: ${JSON.stringify(a)} vs ${JSON.stringify(b)}`;
}
const median = (xs) => { const s = [...xs].sort((p, q) => p - q); return s[Math.floor(s.length / 2)]; };

// ---- the browser ----
const profile = mkdtempSync(join(tmpdir(), "nhsim-chromium-"));
const context = await chromium.launchPersistentContext(profile, {
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  headless: true,
  viewport: { width: 1280, height: 720 },
  args: [
    "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
    "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run",
    "--disable-quic",
    // NHSIM_WEB_WEBGPU=1: WebGPU (SwiftShader's adapter); otherwise the WebGL2 fallback.
    ...(process.env.NHSIM_WEB_WEBGPU === "1" ? ["--enable-unsafe-webgpu"] : []),
  ],
});
const page = context.pages()[0] || (await context.newPage());
const consoleErrors = [];
page.on("console", (m) => {
  if (m.type() === "error") consoleErrors.push(m.text());
  if (process.env.NHSIM_WEB_VERBOSE) console.log(`  [console.${m.type()}] ${m.text()}`);
});
page.on("pageerror", (e) => consoleErrors.push(`page error: ${e.message}`));

const ready = async () => {
  await page.waitForFunction(() => window.nhsim && window.nhsim.timing.firstFrameMs !== null, null, { timeout: 120000 });
};
const frames = (n) => page.evaluate((n) => new Promise((r) => { const f = (k) => (k ? requestAnimationFrame(() => f(k - 1)) : r()); f(n); }), n);

/** Pixel statistics of a screenshot, measured in the page (no PNG library here). */
async function shot(name) {
  const png = await page.screenshot({ path: join(outDir, `${name}.png`) });
  return page.evaluate(async (b64) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = document.createElement("canvas");
    c.width = img.width; c.height = img.height;
    const g = c.getContext("2d");
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const colours = new Set();
    let sum = 0, sum2 = 0;
    for (let i = 0; i < d.length; i += 4 * 7) {
      const y = 0.3 * d[i] + 0.59 * d[i + 1] + 0.11 * d[i + 2];
      sum += y; sum2 += y * y;
      colours.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
    }
    const n = d.length / (4 * 7);
    return { colours: colours.size, std: Math.sqrt(Math.max(0, sum2 / n - (sum / n) ** 2)), width: c.width, height: c.height };
  }, png.toString("base64"));
}

try {
  // 1. A link with overrides: the page opens it, draws, and runs what native runs.
  const overrides = ["obstacles.0.xp=45", "mission.sensing_range=18"];
  const t0 = Date.now();
  await page.goto(`${base}#scene=ch6_auv_single_obstacle&${overrides.map((o) => `set=${encodeURIComponent(o)}`).join("&")}`);
  await ready();
  const readyMs = Date.now() - t0;
  const timing = await page.evaluate(() => window.nhsim.timing);
  await frames(3);
  const webCh6 = await page.evaluate(() => window.nhsim.results());
  check(webCh6.scene === "ch6_auv_single_obstacle", "the link opens its scene", webCh6.scene);
  const d1 = difference(webCh6, native("ch6_auv_single_obstacle", overrides));
  check(!d1, "a link's overrides give native `nhsim run --set`'s results (1e-9)", d1);
  const stats = await shot("ch6_auv_single_obstacle");
  check(stats.colours > 200 && stats.std > 10, "the canvas is not blank", JSON.stringify(stats));
  check(consoleErrors.length === 0, "the page loads with no console error", consoleErrors.join(" | "));

  // 2. set() and scene() through the hook.
  const webSmooth = await page.evaluate(() => window.nhsim.scene("ch4_smooth"));
  check(webSmooth.scenario === "smooth_stabiliser" && (await page.evaluate(() => window.nhsim.sceneName())) === "ch4_smooth",
    "window.nhsim.scene switches the scene");
  const d2 = difference(webSmooth, native("ch4_smooth"));
  check(!d2, "ch4_smooth's results are native's (1e-9)", d2);
  const webSet = await page.evaluate(() => window.nhsim.set("controller.alpha", 1.5));
  const d3 = difference(webSet, native("ch4_smooth", ["controller.alpha=1.5"]));
  check(!d3 && difference(webSet, webSmooth), "window.nhsim.set changes the run as --set does (1e-9)", d3);
  const link = await page.evaluate(() => window.nhsim.link());
  check(link.includes("set=controller.alpha=1.5"), "the link holds the override", link);
  check(decodeURIComponent((await page.evaluate(() => location.hash)).slice(1)) === decodeURIComponent(link), "the address shows the link");

  // 3. The picker: open it and pick the chapter-2 scene.
  await frames(2);
  const picker = await page.evaluate(() => window.nhsim.uiRect("picker"));
  check(!!picker, "the picker is laid out", JSON.stringify(picker));
  if (picker) {
    await page.mouse.click(picker[0] + picker[2] / 2, picker[1] + picker[3] / 2);
    await frames(4);
    const item = await page.evaluate(() => window.nhsim.uiRect("picker:ch2_lie_bracket"));
    if (item) {
      await page.mouse.click(item[0] + Math.min(40, item[2] / 2), item[1] + item[3] / 2);
      await frames(4);
    }
    const picked = await page.evaluate(() => window.nhsim.sceneName());
    check(picked === "ch2_lie_bracket", "the picker switches the scene", `${picked}, item ${JSON.stringify(item)}`);
    await shot("ch2_lie_bracket");
  }

  // 4. A drag on the canvas moves the hill: the run changes, and its link runs natively the same.
  await page.evaluate(() => window.nhsim.scene("ch6_auv_single_obstacle"));
  await frames(4);
  const before = await page.evaluate(() => window.nhsim.results());
  const handles = await page.evaluate(() => window.nhsim.handles());
  const h = handles.find((p) => p);
  check(!!h, "the hill's handle is on screen", JSON.stringify(handles));
  if (h) {
    await page.mouse.move(h[0], h[1]);
    await frames(2);
    await page.mouse.down();
    for (let k = 1; k <= 8; k++) { await page.mouse.move(h[0] + 6 * k, h[1] + 3 * k); await frames(1); }
    await page.mouse.up();
    await frames(3);
    const after = await page.evaluate(() => window.nhsim.results());
    const dragLink = await page.evaluate(() => window.nhsim.link());
    check(!!difference(before, after), "a drag on the canvas changes the run");
    check(dragLink.includes("obstacles.0.xp"), "the drag is in the link as overrides", dragLink);
    const d4 = difference(after, nativeLink(`#${dragLink}`));
    check(!d4, "the dragged state's link gives native `nhsim run --link`'s results (1e-9)", d4);
    // Saved and loaded back, the scene gives the same run.
    const toml = await page.evaluate(() => window.nhsim.sceneToml());
    await page.evaluate((t) => window.nhsim.loadToml("saved_scene.toml", t), toml);
    const reloaded = await page.evaluate(() => window.nhsim.results());
    const d5 = difference(after, reloaded);
    check(!d5 && (await page.evaluate(() => window.nhsim.sceneName())) === "saved_scene", "a saved scene loads back with the same run", d5);
    const tomlFile = join(outDir, "saved_scene.toml");
    writeFileSync(tomlFile, toml);
    const d6 = difference(after, JSON.parse(nativeRun(nativeBin, [tomlFile])));
    check(!d6, "the saved scene runs natively the same (1e-9)", d6);
  }
  await shot("ch6_auv_single_obstacle_dragged");

  // 5. Screenshots of three scenes for a person to look at.
  for (const s of ["ch3_parallel_parking", "ch7_uav_formation_triangle", "ch5_parking"]) {
    await page.evaluate((s) => window.nhsim.scene(s), s);
    await frames(6);
    const st = await shot(s);
    check(st.colours > 100, `${s} draws`, JSON.stringify(st));
  }

  // 6. Every shipped scene: the page runs it as native does, with no error, and draws it.
  const shipped = execFileSync(nativeBin, ["list"], { encoding: "utf8" })
    .split("\n").map((l) => l.split(/\s+/)[0]).filter(Boolean);
  // Known to differ from native past 1e-9: libm's last bits (glibc natively, Rust's libm on
  // wasm32) differ, and these scenes amplify them. ch1_unicycle_physics: rapier's contact solver
  // turns them into other contact events (rapier's `enhanced-determinism` feature would make them
  // agree, and change every native output; the two car scenes agree since their wheels touch as
  // balls). ch6_auv_tracking: its final error differs at 1e-5 (it dives to 4 mrad from the pitch
  // singularity). ch8_smooth_unicycle_ekf: chapter 4's law driven away by noise on purpose, its
  // error grows like e^(βt), so any difference does. Each still has to run with no error and
  // draw; its difference is printed, and a scene that comes to agree is named for removal.
  // Nothing else may differ.
  const knownDivergent = new Set(["ch1_unicycle_physics", "ch6_auv_tracking", "ch8_smooth_unicycle_ekf"]);
  const wrong = [];
  for (const s of shipped) {
    const web = await page.evaluate((s) => window.nhsim.scene(s), s);
    const err = await page.evaluate(() => window.nhsim.error());
    const d = difference(web, native(s));
    await frames(3);
    const st = await shot(`scene_${s}`);
    if (knownDivergent.has(s) && !err && st.colours > 100) {
      console.log(d ? `known ${s} differs from native: ${d}` : `note  ${s} now agrees with native: take it off knownDivergent`);
      continue;
    }
    if (d || err || st.colours <= 100) wrong.push(`${s}: ${d || err || `blank ${JSON.stringify(st)}`}`);
  }
  check(shipped.length >= 15 && wrong.length === 0,
    `every shipped scene (${shipped.length}) runs in the page as natively (1e-9; ${knownDivergent.size} known to differ) and draws`, wrong.join("; "));

  // 7. The bar's exports: "Save frame" downloads a PNG, "Record GIF" a GIF of the next seconds.
  await page.evaluate(() => window.nhsim.scene("ch4_smooth"));
  await frames(3);
  const click = async (name) => {
    const r = await page.evaluate((n) => window.nhsim.uiRect(n), name);
    if (r) await page.mouse.click(r[0] + r[2] / 2, r[1] + r[3] / 2);
    return !!r;
  };
  const download = async (ext, ms) => {
    await page.waitForFunction((e) => window.nhsim.lastDownload().name.endsWith(e), ext, { timeout: ms }).catch(() => {});
    const d = await page.evaluate(() => { const { name, bytes } = window.nhsim.lastDownload(); return { name, bytes }; });
    return d;
  };
  check(await click("save_frame"), "the Save frame button is laid out");
  const png = await download(".png", 20000);
  check(png.name.endsWith(".png") && png.bytes > 1000, "Save frame downloads a PNG", JSON.stringify(png));
  check(await click("record_gif"), "the Record GIF button is laid out");
  const t0Gif = Date.now();
  const gif = await download(".gif", 240000);
  check(gif.name.endsWith(".gif") && gif.bytes > 1000, "Record GIF downloads a GIF", JSON.stringify(gif));
  console.log(`figure: GIF of the next seconds ready ${Date.now() - t0Gif} ms after the click, ${gif.bytes} bytes`);

  // 8. The figures of issue 20's section 5, always printed. A shared 2-core CI machine's load
  // moves the times (first frame 2.2 s measured idle, 7.5 s at a load of 6 on 2 cores), so a
  // check fails only past twice its target: a page or a build gone wrong, not a busy machine.
  const verdict = (v, target) => (v <= target ? "within target" : v <= 2 * target ? "OVER target (under 2×: not failed)" : "OVER 2× target");
  const first = timing.firstFrameMs;
  console.log(`figure: first frame ${Math.round(first)} ms after the page started loading, target 5000 ms: ${verdict(first, 5000)} ` +
    `(wasm compiled and started at ${Math.round(timing.wasmMs)} ms; ${readyMs} ms from goto to ready)`);
  check(first <= 2 * 5000, "first frame within 2× the 5 s target", `${Math.round(first)} ms`);
  const wasm = statSync(join(dist, "nhsim_bg.wasm")).size;
  const gz = gzipSync(readFileSync(join(dist, "nhsim_bg.wasm")), { level: 9 }).length;
  console.log(`figure: wasm ${(wasm / 1e6).toFixed(2)} MB (target 20 MB: ${verdict(wasm, 20e6)}), ` +
    `${(gz / 1e6).toFixed(2)} MB gzipped (target 6 MB: ${verdict(gz, 6e6)})`);
  check(wasm <= 2 * 20e6 && gz <= 2 * 6e6, "wasm within 2× its 20 MB and 6 MB gzipped targets");
  const debugNative = /[\\/]debug[\\/]/.test(nativeBin);
  for (const s of ["ch4_smooth", "ch6_auv_single_obstacle"]) {
    // One definition on both sides: loading the scene (parse, validate, simulate), timed by the
    // app in the page (lastSimulateS) and by `nhsim run` natively (NHSIM_TIMING's "loaded and
    // simulated in"); the median of 5 each.
    const web = [];
    for (let k = 0; k < 5; k++) web.push(await page.evaluate((s) => { window.nhsim.scene(s); return window.nhsim.lastSimulateS(); }, s));
    const nat = [];
    for (let k = 0; k < 5; k++) {
      const r = spawnSync(nativeBin, ["run", s, "--json", "/dev/null"], { env: { ...process.env, NHSIM_TIMING: "1" }, encoding: "utf8" });
      nat.push(1000 * Number(/loaded and simulated in ([0-9.]+) s/.exec(r.stderr || "")?.[1] ?? NaN));
    }
    const webMs = 1000 * median(web);
    const natMs = median(nat);
    const ratio = webMs / natMs;
    console.log(`figure: ${s} re-simulation ${webMs.toFixed(1)} ms in the page, ${natMs.toFixed(1)} ms native ` +
      `(${debugNative ? "a DEBUG nhsim: ratio not meaningful" : "release"}): ${ratio.toFixed(2)}×, target 3×: ${verdict(ratio, 3)}`);
    check(Number.isFinite(ratio) && (debugNative || ratio <= 2 * 3), `${s} re-simulates within 2× the 3× native target`, `${ratio.toFixed(2)}×`);
  }
  check(consoleErrors.length === 0, "no console error during the test", consoleErrors.join(" | "));
} catch (e) {
  check(false, "the browser test ran to its end", e.stack || String(e));
} finally {
  await context.close();
  server.close();
  rmSync(profile, { recursive: true, force: true });
}
console.log(`screenshots in ${outDir}`);
console.log(`${passes} passed, ${failures} failed`);
process.exit(failures ? 1 : 0);
