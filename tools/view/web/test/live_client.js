// Functional check of swarm_view with the official Foxglove client (@foxglove/ws-protocol)
// during a real SITL run, run by tests/functional/view/view_live_test.sh.
//   node live_client.js --url ws://127.0.0.1:PORT --max-s S --min-hz HZ --uavs A[,B]
// Connects (retrying until the server is up), subscribes to every channel, validates every
// /swarm/scene and /swarm/tf message against @foxglove/schemas, and until the server goes
// away (end of the run) records the scene rate and the live UAV counts. Alongside it:
//   - a bad client sends a malformed frame, an unknown op, a subscription to a missing
//     channel and a binary frame: it must get one error status for each and keep its
//     connection (and its data);
//   - a stalled client subscribes to everything and never reads;
//   - --extra N more Foxglove clients subscribe to /swarm/scene: each must get scenes.
// Exit 0 when every check holds; otherwise prints the failures and exits 1.
"use strict";
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const { SceneUpdate, FrameTransforms } = require("@foxglove/schemas/jsonschema");
const Ajv = require("ajv");
const WebSocket = require("ws");
const { connectFoxglove } = require("./connect");

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, "")] = process.argv[i + 1];
const url = args.url;
const maxS = Number(args["max-s"] || 120);
const minHz = Number(args["min-hz"] || 20);
const extra = Number(args.extra || 0);
const expectUavs = (args.uavs || "").split(",").filter((s) => s).map(Number);
const failures = [];
const fail = (m) => failures.push(m);

const ajv = new Ajv({ allErrors: false, strict: false });
const validate = { scene: ajv.compile(SceneUpdate), tf: ajv.compile(FrameTransforms) };
const decoder = new TextDecoder();

const stats = { scene: 0, tf: 0, metrics: 0, sceneTimes: [], invalid: 0, firstInvalid: "",
                drawnCounts: [], liveCounts: [], steps: [], schemaMismatch: [] };

let mainDone;
const mainClosed = new Promise((resolve) => { mainDone = resolve; });
function setupMain(client) {
  {
    const byChannel = new Map();
    const official = { "foxglove.SceneUpdate": SceneUpdate, "foxglove.FrameTransforms": FrameTransforms };
    client.on("advertise", (channels) => {
      for (const ch of channels) {
        byChannel.set(client.subscribe(ch.id), ch);
        if (official[ch.schemaName] && JSON.stringify(JSON.parse(ch.schema || "null")) !==
            JSON.stringify(official[ch.schemaName]))
          stats.schemaMismatch.push(ch.topic);
      }
    });
    client.on("message", ({ subscriptionId, data }) => {
      const ch = byChannel.get(subscriptionId);
      if (!ch) return fail("message for unknown subscription " + subscriptionId);
      const msg = JSON.parse(decoder.decode(data));
      if (ch.topic === "/swarm/scene") {
        stats.scene++;
        stats.sceneTimes.push(Date.now());
        if (!validate.scene(msg)) {
          stats.invalid++;
          stats.firstInvalid ||= JSON.stringify(validate.scene.errors[0]);
        }
        stats.drawnCounts.push(msg.entities.filter((e) => /^uav_\d+$/.test(e.id)).length);
      } else if (ch.topic === "/swarm/tf") {
        stats.tf++;
        if (!validate.tf(msg)) {
          stats.invalid++;
          stats.firstInvalid ||= JSON.stringify(validate.tf.errors[0]);
        }
      } else if (ch.topic === "/swarm/metrics") {
        stats.metrics++;
        stats.liveCounts.push(msg.live);
        stats.steps.push(msg.step);
      }
    });
    let opened = false;  // a refused attempt closes too
    client.on("open", () => { opened = true; });
    client.on("close", () => { if (opened) mainDone(); });
  }
}

// A raw client that misbehaves; resolves with what it saw.
function badClient() {
  return new Promise((resolve) => {
    const seen = { errors: [], dataFrames: 0, open: false, closedEarly: false };
    const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
    ws.on("open", () => {
      seen.open = true;
      ws.send("{this is not json");
      ws.send(JSON.stringify({ op: "fly", speed: 9 }));
      ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 7, channelId: 999 }] }));
      ws.send(Buffer.from([0x01, 0x02, 0x03]));
    });
    ws.on("message", (data, isBinary) => {
      if (isBinary) { seen.dataFrames++; return; }
      const m = JSON.parse(data.toString());
      if (m.op === "status" && m.level === 2) seen.errors.push(m.message);
      if (m.op === "advertise") {
        const scene = m.channels.find((c) => c.topic === "/swarm/scene");
        ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 1, channelId: scene.id }] }));
      }
    });
    ws.on("close", () => resolve(seen));
    ws.on("error", () => {});
    setTimeout(() => { seen.closedEarly = ws.readyState !== WebSocket.OPEN; ws.terminate(); resolve(seen); },
               Math.min(maxS, 8) * 1000);
  });
}

// Subscribes to every channel, then stops reading its socket for good.
function stalledClient() {
  const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  ws.on("error", () => {});
  ws.on("message", (data, isBinary) => {
    if (isBinary) return;
    const m = JSON.parse(data.toString());
    if (m.op !== "advertise") return;
    ws.send(JSON.stringify({ op: "subscribe",
                             subscriptions: m.channels.map((c, i) => ({ id: i, channelId: c.id })) }));
    setTimeout(() => ws._socket.pause(), 50);
  });
  return ws;
}

// A plain Foxglove client on /swarm/scene; counts what it gets.
function extraClient() {
  const seen = { scenes: 0 };
  const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const c = new FoxgloveClient({ ws });
  c.on("advertise", (chs) => chs.filter((ch) => ch.topic === "/swarm/scene").forEach((ch) => c.subscribe(ch.id)));
  c.on("message", () => seen.scenes++);
  c.on("error", () => {});
  seen.client = c;
  return seen;
}

(async () => {
  const client = await connectFoxglove(url, setupMain, 60000);
  if (!client) { fail("could not connect to " + url); console.error(failures.join("\n")); process.exit(1); }
  const extras = Array.from({ length: extra }, extraClient);
  setTimeout(() => { client.close(); mainDone(); }, maxS * 1000);
  const stalled = stalledClient();
  const [, bad] = await Promise.all([mainClosed, badClient()]);
  stalled.terminate();
  const extraScenes = extras.map((e) => e.scenes);
  extras.forEach((e) => e.client.close());

  // Rate over the window in which scenes arrived (the run's length in lockstep).
  const t = stats.sceneTimes;
  const hz = t.length > 1 ? (t.length - 1) / ((t[t.length - 1] - t[0]) / 1000) : 0;
  const distinct = [...new Set(stats.drawnCounts)];
  console.log(`scene ${stats.scene} msgs at ${hz.toFixed(1)} Hz, tf ${stats.tf}, metrics ${stats.metrics}, ` +
              `invalid ${stats.invalid}, drawn UAV counts seen ${JSON.stringify(distinct)}, ` +
              `live counts ${JSON.stringify([...new Set(stats.liveCounts)])}, ` +
              `steps ${stats.steps[0]}..${stats.steps[stats.steps.length - 1]}`);
  console.log(`bad client: ${bad.errors.length} error statuses (${JSON.stringify(bad.errors)}), ` +
              `${bad.dataFrames} data frames after them, closed early: ${bad.closedEarly}`);
  if (stats.scene < 10) fail(`only ${stats.scene} /swarm/scene messages`);
  if (hz < minHz) fail(`/swarm/scene at ${hz.toFixed(1)} Hz < ${minHz} Hz`);
  if (stats.invalid > 0) fail(`${stats.invalid} messages fail the @foxglove/schemas schema: ${stats.firstInvalid}`);
  if (stats.schemaMismatch.length) fail(`advertised schema differs from @foxglove/schemas: ${stats.schemaMismatch}`);
  if (stats.tf === 0 || stats.metrics === 0) fail("no /swarm/tf or /swarm/metrics message");
  for (let i = 1; i < stats.steps.length; ++i)
    if (stats.steps[i] < stats.steps[i - 1]) { fail(`metrics step went back ${stats.steps[i - 1]} -> ${stats.steps[i]}`); break; }
  if (expectUavs.length) {
    // Drawn UAV counts, in order of appearance once the first full swarm is up.
    const start = stats.drawnCounts.indexOf(expectUavs[0]);
    if (start < 0) fail(`never drew ${expectUavs[0]} UAVs`);
    const last = stats.drawnCounts[stats.drawnCounts.length - 1];
    if (last !== expectUavs[expectUavs.length - 1])
      fail(`last scene drew ${last} UAVs, expected ${expectUavs[expectUavs.length - 1]}`);
    const lastLive = stats.liveCounts[stats.liveCounts.length - 1];
    if (lastLive !== expectUavs[expectUavs.length - 1])
      fail(`last metrics live count ${lastLive}, expected ${expectUavs[expectUavs.length - 1]}`);
    for (const n of stats.drawnCounts.slice(start))
      if (!expectUavs.includes(n)) { fail(`drew ${n} UAVs, expected only ${expectUavs}`); break; }
  }
  if (extra) console.log(`${extra} extra clients got ${Math.min(...extraScenes)}..${Math.max(...extraScenes)} scenes each`);
  if (extraScenes.some((n) => n < 10)) fail(`an extra client got fewer than 10 scenes: ${extraScenes}`);
  if (!bad.open) fail("bad client could not connect");
  if (bad.errors.length !== 4) fail(`bad client got ${bad.errors.length} error statuses, expected 4`);
  if (bad.closedEarly) fail("bad client's connection was closed");
  if (bad.dataFrames === 0) fail("bad client got no data after its bad messages");
  if (failures.length) { console.error("FAIL:\n  " + failures.join("\n  ")); process.exit(1); }
  console.log("PASS");
  process.exit(0);  // the timers of the connections are still pending
})();
