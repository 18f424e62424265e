// End-to-end test of `illum serve` in a real browser: Debian's Chromium, headless, driven by
// playwright-core. It starts the server on a scene it writes, moves the Ks and n sliders (found
// by their labels), waits for the frame's data-frame to change, compares the frame's pixels with
// `illum render` of the same scene and values (exactly, after PNG decoding), clicks a pixel and
// checks the probe's numbers against the model recomputed from the probe's own vectors and
// against the frame, reports the slider-to-frame latency, and saves a screenshot for the docs.
//
// ILLUM_BIN names the binary (default: target/debug/illum); CHROMIUM the browser
// (default: /usr/bin/chromium); SCREENSHOT where the picture goes (default:
// docs/images/serve.png).
import { test } from "node:test";
import assert from "node:assert/strict";
import { spawn, execFileSync } from "node:child_process";
import { mkdtempSync, writeFileSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, resolve, dirname } from "node:path";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";
import { decodePng } from "./png.mjs";

const here = dirname(fileURLToPath(import.meta.url));
const root = resolve(here, "../..");
const bin = process.env.ILLUM_BIN || join(root, "target/debug/illum");
const browserPath = process.env.CHROMIUM || "/usr/bin/chromium";
const screenshot = process.env.SCREENSHOT || join(root, "docs/images/serve.png");
// The flags Chromium needs on a machine without a network (and without a sandbox).
const FLAGS = [
  "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
  "--disable-background-networking", "--disable-component-update", "--disable-sync",
];

// The lecture's sphere; `material` is filled in per render.
function sceneToml(m) {
  const f = (v) => (Number.isInteger(Number(v)) ? Number(v).toFixed(1) : String(v));
  return `[image]
width = 640
height = 480
background = [0.03, 0.035, 0.045]
[camera]
eye = [0.0, 0.0, 4.2]
fov_y = 40.0
[ambient]
intensity = [0.5, 0.5, 0.5]
[[light]]
kind = "point"
position = [-4.0, 4.0, 6.0]
intensity = [1.0, 1.0, 1.0]
attenuation = { p = 0.5, k = 0.25 }
[[object]]
mesh = "sphere"
segments = ${m.segments}
material = { ka = ${f(m.ka)}, kd = ${f(m.kd)}, ks = ${f(m.ks)}, n = ${f(m.n)} }
`;
}

function startServer(scene) {
  const child = spawn(bin, ["serve", scene, "--port", "0"], { stdio: ["ignore", "pipe", "pipe"] });
  return new Promise((ok, fail) => {
    let out = "";
    const timer = setTimeout(() => fail(new Error("illum serve printed no address: " + out)), 20000);
    child.stdout.on("data", (d) => {
      out += d;
      const m = out.match(/http:\/\/[^ ]+\//);
      if (m) {
        clearTimeout(timer);
        ok({ child, url: m[0] });
      }
    });
    child.on("exit", (code) => fail(new Error(`illum serve exited with ${code}: ${out}`)));
  });
}

function percentile(values, p) {
  const s = [...values].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.ceil((p / 100) * s.length) - 1)];
}

// Sets a slider as a person's drag does (value, then an input event) and resolves with the
// time from the event to the new frame on screen (data-frame incremented after decoding).
async function move(slider, value) {
  return slider.evaluate((input, v) => new Promise((done) => {
    const frame = document.getElementById("frame");
    const before = frame.dataset.frame;
    const t0 = performance.now();
    const watch = new MutationObserver(() => {
      if (frame.dataset.frame !== before) {
        watch.disconnect();
        done(performance.now() - t0);
      }
    });
    watch.observe(frame, { attributes: true, attributeFilter: ["data-frame"] });
    input.value = v;
    input.dispatchEvent(new Event("input", { bubbles: true }));
  }), String(value));
}

// The canvas's pixels as shown (RGBA), passed out of the page as base64 (a plain array of 1.2
// million numbers takes the protocol tens of seconds).
async function framePixels(page) {
  const { width, height, data } = await page.evaluate(() => {
    const c = document.getElementById("frame");
    const bytes = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    let text = "";
    for (let i = 0; i < bytes.length; i += 0x8000) {
      text += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
    }
    return { width: c.width, height: c.height, data: btoa(text) };
  });
  return { width, height, channels: 4, data: Buffer.from(data, "base64") };
}

function renderWithCli(dir, material, name) {
  const scene = join(dir, name + ".toml");
  const out = join(dir, name + ".png");
  writeFileSync(scene, sceneToml(material));
  execFileSync(bin, ["render", scene, "-o", out], { stdio: "pipe" });
  return decodePng(readFileSync(out));
}

// Every RGB value of `a` equals `b`'s (either RGB or RGBA); `a`'s alpha, if any, is opaque.
function samePixels(a, b, what) {
  assert.equal(a.width, b.width, what + ": width");
  assert.equal(a.height, b.height, what + ": height");
  let differing = 0;
  for (let p = 0; p < a.width * a.height; p++) {
    for (let c = 0; c < 3; c++) {
      if (a.data[p * a.channels + c] !== b.data[p * b.channels + c]) differing++;
    }
    if (a.channels === 4 && a.data[p * 4 + 3] !== 255) differing++;
  }
  assert.equal(differing, 0, `${what}: ${differing} channel values differ`);
}

const srgb8 = (x) => {
  const c = Math.min(Math.max(x, 0), 1);
  const v = c <= 0.0031308 ? 12.92 * c : 1.055 * Math.pow(c, 1 / 2.4) - 0.055;
  return Math.round(v * 255);
};

const t0 = Date.now();
const phase = (what) => console.log(`${((Date.now() - t0) / 1000).toFixed(1)} s: ${what}`);

test("illum serve in headless Chromium", { timeout: 600000 }, async () => {
  const dir = mkdtempSync(join(tmpdir(), "illum-serve-"));
  const profile = mkdtempSync(join(tmpdir(), "illum-chromium-"));
  const start = { ka: 0.6, kd: 0.5, ks: 0.4, n: 20, segments: 48 };
  const scene = join(dir, "scene.toml");
  writeFileSync(scene, sceneToml(start));
  const server = await startServer(scene);
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: browserPath,
    headless: true,
    args: FLAGS,
    viewport: { width: 1080, height: 900 },
  });
  try {
    const page = context.pages()[0] || (await context.newPage());
    phase("browser started");
    await page.goto(server.url);
    await page.waitForFunction(() => Number(document.getElementById("frame").dataset.frame) >= 1);

    // The first frame is the scene as it is.
    samePixels(await framePixels(page), renderWithCli(dir, start, "start"), "first frame");

    phase("first frame checked");
    // Move Ks, then n, one step at a time, each time waiting for the new frame.
    const ks = page.getByLabel("Ks", { exact: true });
    const n = page.getByLabel("n", { exact: true });
    assert.equal(await ks.getAttribute("type"), "range");
    const latencies = [];
    for (let i = 0; i <= 20; i++) latencies.push(await move(ks, (i * 0.05).toFixed(2)));
    const exponents = [1, 2, 3, 5, 8, 10, 15, 20, 30, 40, 50, 60, 80, 100, 120, 150, 200, 150, 100, 60, 37];
    for (const e of exponents) latencies.push(await move(n, e));
    const now = { ...start, ks: "1.00", n: 37 };
    const cli = renderWithCli(dir, now, "moved");
    samePixels(await framePixels(page), cli, "after the moves");
    // GET /api/render with the same keys returns the PNG `illum render` writes, pixel for pixel.
    const png = await (await fetch(server.url + "api/render?ks=1.00&n=37")).arrayBuffer();
    samePixels(decodePng(new Uint8Array(png)), cli, "/api/render");

    phase("moves done");
    // A burst of moves without waiting: only the latest state needs to reach the screen.
    const before = Number(await page.locator("#frame").getAttribute("data-frame"));
    await ks.evaluate((input) => {
      for (let i = 0; i < 12; i++) {
        input.value = (0.3 + i * 0.01).toFixed(2);
        input.dispatchEvent(new Event("input", { bubbles: true }));
      }
    });
    await page.waitForFunction(
      ([b]) => Number(document.getElementById("frame").dataset.frame) > b &&
        window.illum.latencies.length > 0 && !document.hidden,
      [before],
    );
    // Wait until no request is pending: the frame count stops growing.
    let last = -1;
    for (;;) {
      await page.waitForTimeout(300);
      const f = Number(await page.locator("#frame").getAttribute("data-frame"));
      if (f === last) break;
      last = f;
    }
    const burstFrames = last - before;
    assert.ok(burstFrames >= 1 && burstFrames < 12, `a burst of 12 moves drew ${burstFrames} frames`);
    samePixels(await framePixels(page), renderWithCli(dir, { ...now, ks: "0.41" }, "burst"), "after the burst");

    phase("burst done");
    // Click a pixel on the sphere's lit side and read the probe.
    const box = await page.locator("#frame").boundingBox();
    const px = 280, py = 200;
    await page.evaluate(() => { window.illum.lastProbe = null; });
    await page.mouse.click(box.x + px + 0.5, box.y + py + 0.5);
    await page.waitForFunction(() => window.illum.lastProbe && window.illum.lastProbe.hit);
    const p = await page.evaluate(() => window.illum.lastProbe);
    assert.equal(p.x, px);
    assert.equal(p.y, py);
    const m = p.model;
    const l = m.lights[0];
    const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const N = m.N, L = l.L, V = m.V;
    const near = (a, b, what) => assert.ok(Math.abs(a - b) <= 2e-5 * Math.max(1, Math.abs(b)), `${what}: ${a} vs ${b}`);
    near(dot(N, L), l.NdotL, "N.L");
    const R = N.map((x, i) => 2 * dot(N, L) * x - L[i]);
    R.forEach((x, i) => near(x, l.R[i], "R"));
    near(dot(R, V), l.RdotV, "R.V");
    const d = l.distance;
    near(1 / (Math.pow(d, 0.5) + 0.25), l.attenuation, "attenuation 1 / (d^p + K)");
    const mat = p.material;
    for (let c = 0; c < 3; c++) {
      const diffuse = l.attenuation * l.Il[c] * mat.Kd[c] * Math.max(dot(N, L), 0);
      const specular = l.attenuation * l.Il[c] * mat.Ks[c] * Math.pow(Math.max(dot(R, V), 0), mat.n);
      near(diffuse, l.diffuse[c], "diffuse");
      near(specular, l.specular[c], "specular");
      near(mat.Ka[c] * p.Ia[c] + diffuse + specular, m.I[c], "I");
    }
    // The page shows what the API computes, and the frame shows that intensity at the pixel.
    const api = await (await fetch(server.url + "api/probe?" + (await page.evaluate(() => {
      const q = new URLSearchParams();
      document.querySelectorAll("input[type=range]").forEach((i) => q.set(i.id.slice(4), i.value));
      return q.toString();
    })) + `&x=${px}&y=${py}`)).json();
    assert.deepEqual(api.model.I, p.model.I);
    const pixels = await framePixels(page);
    const at = (py * pixels.width + px) * pixels.channels;
    for (let c = 0; c < 3; c++) {
      assert.ok(Math.abs(pixels.data[at + c] - srgb8(m.I[c])) <= 1, `pixel ${pixels.data[at + c]} vs probe ${srgb8(m.I[c])}`);
    }
    const shown = await page.locator("#probe").innerText();
    assert.ok(shown.includes("N·L") && shown.includes(l.NdotL.toFixed(3)), shown);

    phase("probe checked");
    const p50 = percentile(latencies, 50), p95 = percentile(latencies, 95);
    console.log(`slider-to-frame latency over ${latencies.length} moves at 640x480: ` +
      `p50 ${p50.toFixed(1)} ms, p95 ${p95.toFixed(1)} ms, max ${Math.max(...latencies).toFixed(1)} ms ` +
      `(target p95 <= 50 ms); a burst of 12 moves drew ${burstFrames} frames`);

    // The screenshot for the docs: Gouraud on a coarse sphere, the scan-line construction on.
    await page.locator("label[for=ctl-shading-gouraud]").click();
    await move(page.getByLabel("segments", { exact: true }), 12);
    await page.locator("#ctl-kd_color").fill("#e39a5b");
    await move(ks, "0.45");
    await move(n, 20);
    await page.getByLabel("scanline", { exact: true }).check();
    await page.mouse.move(box.x + 300, box.y + 205);
    await page.waitForTimeout(400);
    await page.mouse.move(box.x + 301, box.y + 206);
    await page.waitForTimeout(400);
    phase("screenshot set up");
    await page.screenshot({ path: screenshot, fullPage: true });
  } finally {
    await context.close();
    server.child.kill("SIGINT");
    rmSync(dir, { recursive: true, force: true });
    rmSync(profile, { recursive: true, force: true });
  }
});
