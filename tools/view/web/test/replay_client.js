// Functional check of swarm_view --replay with the official Foxglove client
// (@foxglove/ws-protocol), run by tests/functional/view/view_replay_test.sh:
//   node replay_client.js --url ws://127.0.0.1:PORT --expect FILE --steps A,B
// FILE holds the recorded positions of steps A and B ("step id x y z" per line, taken from the
// run's trajectory.csv by the script). The client checks that the server declares `time` and
// `parameters`, then drives playback through setParameters:
//   pause + seek to A  -> the scene's frames and /swarm/tf hold A's recorded positions, the
//                         Message Data timestamp is A's simulated time, and nothing moves on
//                         while paused;
//   seek back to B     -> B's positions;
//   play at speed 2    -> steps rise, Time messages rise with them;
//   a bad speed        -> an error status, the connection stays.
// Every /swarm/scene and /swarm/tf message must validate against @foxglove/schemas.
"use strict";
const fs = require("fs");
const { SceneUpdate, FrameTransforms } = require("@foxglove/schemas/jsonschema");
const Ajv = require("ajv");
const { connectFoxglove } = require("./connect");

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, "")] = process.argv[i + 1];
const [stepA, stepB] = args.steps.split(",").map(Number);
const expected = new Map();  // step -> Map(id -> [x, y, z])
for (const line of fs.readFileSync(args.expect, "utf8").split("\n").filter((l) => l.trim())) {
  const [s, id, x, y, z] = line.trim().split(/\s+/).map(Number);
  if (!expected.has(s)) expected.set(s, new Map());
  expected.get(s).set(id, [x, y, z]);
}
const failures = [];
const fail = (m) => failures.push(m);
const ajv = new Ajv({ strict: false });
const validate = { "/swarm/scene": ajv.compile(SceneUpdate), "/swarm/tf": ajv.compile(FrameTransforms) };
const decoder = new TextDecoder();
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

const seen = { info: null, invalid: 0, firstInvalid: "", log: [], times: [], errors: [] };
const topicOf = new Map();
const latest = {};
function setup(client) {
  client.on("serverInfo", (i) => { seen.info = i; });
  client.on("status", (s) => { if (s.level === 2) seen.errors.push(s.message); });
  client.on("time", (t) => seen.times.push({ at: Date.now(), ns: t.timestamp }));
  client.on("advertise", (chs) => chs.forEach((c) => topicOf.set(client.subscribe(c.id), c.topic)));
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const topic = topicOf.get(subscriptionId);
    const msg = JSON.parse(decoder.decode(data));
    if (validate[topic] && !validate[topic](msg)) {
      seen.invalid++;
      seen.firstInvalid ||= `${topic}: ${JSON.stringify(validate[topic].errors[0])}`;
    }
    latest[topic] = { msg, timestamp, at: Date.now() };
    if (topic === "/swarm/metrics") seen.log.push({ at: Date.now(), step: msg.step, replay: msg.replay, ts: timestamp });
  });
}

(async () => {
  const client = await connectFoxglove(args.url, setup, 30000);
  if (!client) { console.error("FAIL: could not connect to " + args.url); process.exit(1); }
  const set = (params) => client.setParameters(params, "test");
  // Waits until /swarm/metrics reports `step`; the scene and tf of the same update follow it
  // in the same tick, so wait a little more for them.
  const waitStep = async (step, what) => {
    const until = Date.now() + 10000;
    while (Date.now() < until) {
      const m = latest["/swarm/metrics"];
      if (m && m.msg.step === step && latest["/swarm/tf"] && latest["/swarm/scene"]) {
        await sleep(200);
        return true;
      }
      await sleep(20);
    }
    fail(`${what}: never reached step ${step} (last ${latest["/swarm/metrics"]?.msg.step})`);
    return false;
  };
  const checkPositions = (step, what) => {
    const want = expected.get(step);
    if (!want) return fail(`${what}: no expected positions for step ${step}`);
    const tf = latest["/swarm/tf"].msg.transforms;
    if (tf.length !== want.size) fail(`${what}: ${tf.length} transforms, recorded ${want.size} UAVs`);
    for (const t of tf) {
      const id = Number(t.child_frame_id.replace("uav_", ""));
      const p = want.get(id);
      if (!p) { fail(`${what}: uav ${id} not recorded at step ${step}`); continue; }
      const d = Math.hypot(t.translation.x - p[0], t.translation.y - p[1], t.translation.z - p[2]);
      if (d > 1e-9) fail(`${what}: uav ${id} at ${JSON.stringify(t.translation)}, recorded ${p}`);
    }
    const drawn = latest["/swarm/scene"].msg.entities.filter((e) => /^uav_\d+$/.test(e.id)).length;
    if (drawn !== want.size) fail(`${what}: scene draws ${drawn} UAVs, recorded ${want.size}`);
    const m = latest["/swarm/metrics"];
    if (m.msg.replay.playing) fail(`${what}: replay says playing while paused`);
    if (Math.abs(Number(m.timestamp) / 1e9 - m.msg.time_s) > 1e-6)
      fail(`${what}: Message Data timestamp ${m.timestamp} ns is not the frame's time ${m.msg.time_s} s`);
  };

  await sleep(500);
  if (!seen.info) fail("no serverInfo");
  else for (const c of ["time", "parameters"])
    if (!seen.info.capabilities.includes(c)) fail(`serverInfo lacks capability ${c}`);

  // 1. pause, seek to A.
  set([{ name: "replay/playing", value: false }, { name: "replay/step", value: stepA }]);
  if (await waitStep(stepA, "seek A")) checkPositions(stepA, "seek A");
  // Paused: whatever arrives now stays at A.
  const pausedFrom = Date.now();
  await sleep(1000);
  const whilePaused = seen.log.filter((l) => l.at > pausedFrom);
  if (whilePaused.some((l) => l.step !== stepA)) fail(`steps moved while paused: ${whilePaused.map((l) => l.step)}`);
  console.log(`paused at step ${stepA}: ${whilePaused.length} updates in 1 s (all step ${stepA})`);

  // 2. seek back to B.
  set([{ name: "replay/step", value: stepB }]);
  if (await waitStep(stepB, "seek B")) checkPositions(stepB, "seek B");

  // 3. play at speed 2: steps rise, so do the Time messages.
  const playFrom = Date.now();
  set([{ name: "replay/speed", value: 2 }, { name: "replay/playing", value: true }]);
  await sleep(1000);
  const playing = seen.log.filter((l) => l.at > playFrom + 100);
  const steps = playing.map((l) => l.step);
  const times = seen.times.filter((t) => t.at > playFrom + 100).map((t) => t.ns);
  for (let i = 1; i < steps.length; ++i) if (steps[i] < steps[i - 1]) { fail(`steps went back while playing: ${steps}`); break; }
  for (let i = 1; i < times.length; ++i) if (times[i] < times[i - 1]) { fail("Time went back while playing"); break; }
  // 2x real time for ~0.9 s of wall time: ~180 steps of 10 ms.
  const advanced = steps.length ? steps[steps.length - 1] - steps[0] : 0;
  if (advanced < 100 || advanced > 260) fail(`played ${advanced} steps in ~0.9 s at speed 2 (expected ~180)`);
  if (playing.length && playing[playing.length - 1].replay.speed !== 2) fail("replay speed is not 2");
  if (times.length < 10) fail(`only ${times.length} Time messages while playing`);
  console.log(`played at speed 2: steps ${steps[0]}..${steps[steps.length - 1]} in ${playing.length} updates, ` +
              `${times.length} Time messages`);

  // 4. a bad value is refused with an error status.
  set([{ name: "replay/speed", value: -3 }]);
  await sleep(300);
  if (!seen.errors.some((e) => e.includes("replay/speed"))) fail(`no error status for a bad speed: ${seen.errors}`);

  if (seen.invalid) fail(`${seen.invalid} messages fail @foxglove/schemas: ${seen.firstInvalid}`);
  client.close();
  if (failures.length) { console.error("FAIL:\n  " + failures.join("\n  ")); process.exit(1); }
  console.log("PASS");
  process.exit(0);
})();
