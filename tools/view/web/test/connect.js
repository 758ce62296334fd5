// The official Foxglove client, connected with retries while the server is not up yet.
// `setup(client)` attaches the handlers before any message can arrive (serverInfo and
// advertise come right after the handshake). Resolves to the open client, or to null once
// `timeoutMs` passed without a connection.
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");

function connectFoxglove(url, setup, timeoutMs) {
  return new Promise((resolve) => {
    const deadline = Date.now() + timeoutMs;
    const attempt = () => {
      const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
      setup(client);
      let opened = false;
      client.on("open", () => { opened = true; resolve(client); });
      client.on("error", () => {});
      client.on("close", () => {
        if (!opened && Date.now() < deadline) setTimeout(attempt, 200);
        else if (!opened) resolve(null);
      });
    };
    attempt();
  });
}

module.exports = { connectFoxglove };
