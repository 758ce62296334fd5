// Loads swarm_view's page in headless Chromium (puppeteer-core) during a run, run by
// tests/functional/view/view_page_test.sh:
//   node page_test.js --chromium BIN --url http://127.0.0.1:PORT/ --uavs N --screenshot FILE
// Passes when the page reports N UAVs drawn (body data-drawn) and a rising step count
// (body data-step), then saves a screenshot.
// With --replay STEP (swarm_view --replay): the page's own controls must work: pause holds
// the step, the seek slider moves to STEP, play moves on from there.
"use strict";
const puppeteer = require("puppeteer-core");

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, "")] = process.argv[i + 1];
const uavs = Number(args.uavs);

(async () => {
  const browser = await puppeteer.launch({
    executablePath: args.chromium,
    headless: true,
    args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
           "--window-size=1280,720"],
    defaultViewport: { width: 1280, height: 720 },
  });
  let ok = false;
  try {
    const page = await browser.newPage();
    const errors = [];
    page.on("pageerror", (e) => errors.push(String(e)));
    await page.goto(args.url, { waitUntil: "load", timeout: 30000 });
    const drawn = `Number(document.body.dataset.drawn) === ${uavs} && Number(document.body.dataset.step) > 0`;
    await page.waitForFunction(drawn, { timeout: 60000, polling: 50 });
    const s1 = await page.evaluate(() => Number(document.body.dataset.step));
    await page.waitForFunction((s) => Number(document.body.dataset.step) > s, { timeout: 20000, polling: 50 }, s1);
    const s2 = await page.evaluate(() => Number(document.body.dataset.step));
    // Let the trails and the E plot grow a little before the picture.
    await new Promise((r) => setTimeout(r, Number(args["settle-ms"] || 1500)));
    if (args.screenshot) await page.screenshot({ path: args.screenshot });
    if (args.replay) {
      const target = Number(args.replay);
      const step = () => page.evaluate(() => Number(document.body.dataset.step));
      await page.waitForSelector("#replay:not([hidden])", { timeout: 10000 });
      await page.click("#replay-play");  // pause
      await page.waitForFunction(() => document.body.dataset.replay === "paused", { timeout: 5000, polling: 50 });
      const held = await step();
      await new Promise((r) => setTimeout(r, 700));
      if ((await step()) !== held) throw new Error(`step moved while paused: ${held} -> ${await step()}`);
      await page.$eval("#replay-seek", (el, v) => { el.value = String(v); el.dispatchEvent(new Event("input")); }, target);
      await page.waitForFunction((t) => Number(document.body.dataset.step) === t, { timeout: 5000, polling: 50 }, target);
      await page.click("#replay-play");  // play on from the target
      await page.waitForFunction((t) => Number(document.body.dataset.step) > t, { timeout: 5000, polling: 50 }, target);
      console.log(`replay controls: paused at ${held}, seek to ${target}, playing on to ${await step()}`);
    }
    if (!args.replay) {
      // Each event once (the metrics repeat the newest 32 in every message).
      const lines = await page.evaluate(() => [...document.querySelectorAll("#events div:not(.status)")]
        .map((d) => d.textContent).filter((t) => t.startsWith("step ")));
      const twice = lines.filter((t, i) => lines.indexOf(t) !== i);
      if (twice.length) throw new Error(`events listed more than once: ${[...new Set(twice)].slice(0, 3)}`);
      console.log(`${lines.length} events listed, each once`);
    }
    const hud = await page.evaluate(() => document.getElementById("hud").textContent);
    console.log(`page drew ${uavs} UAVs, step ${s1} -> ${s2}; hud: ${hud.replace(/\n/g, " | ")}`);
    if (errors.length) console.log(`FAIL: page errors: ${errors.join("; ")}`);
    else ok = true;
  } catch (e) {
    console.log(`FAIL: ${e.message}`);
  } finally {
    await browser.close();
  }
  process.exit(ok ? 0 : 1);
})();
