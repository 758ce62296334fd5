// tools/bench/view-cost's watcher: one official Foxglove client (@foxglove/ws-protocol) that
// subscribes to every channel swarm_view advertises and reads until the server goes away,
// as Foxglove or the page would. Prints "view_client: N messages, M bytes, cpu C s".
//   NODE_PATH=tools/view/web/node_modules node view_client.js ws://127.0.0.1:PORT
"use strict";
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");

const url = process.argv[2];
let messages = 0, bytes = 0, opened = false;
const deadline = Date.now() + 120000;
function attempt() {
  const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
  client.on("advertise", (chs) => chs.forEach((c) => client.subscribe(c.id)));
  client.on("message", ({ data }) => { messages++; bytes += data.byteLength; });
  client.on("open", () => { opened = true; });
  client.on("error", () => {});
  client.on("close", () => {
    if (opened) {
      const cpu = process.cpuUsage();
      console.log(`view_client: ${messages} messages, ${bytes} bytes, cpu ${((cpu.user + cpu.system) / 1e6).toFixed(2)} s`);
      process.exit(0);
    }
    if (Date.now() < deadline) setTimeout(attempt, 100);
    else { console.log("view_client: could not connect"); process.exit(1); }
  });
}
attempt();
