// npm postinstall: writes the official JSON Schemas that swarm_view advertises
// (from @foxglove/schemas) as schemas/foxglove.<Name>.json. swarm_view reads them at start.
"use strict";
const fs = require("fs");
const path = require("path");
let schemas;
try {
  schemas = require("@foxglove/schemas/jsonschema");
} catch (e) {
  // A production install (--omit=dev) has no @foxglove/schemas: swarm_view then advertises
  // its channels without a schema.
  console.log("write-schemas: @foxglove/schemas not installed, no schemas written");
  process.exit(0);
}
const out = path.join(__dirname, "schemas");
fs.mkdirSync(out, { recursive: true });
for (const name of ["SceneUpdate", "FrameTransforms"]) {
  const file = path.join(out, `foxglove.${name}.json`);
  fs.writeFileSync(file, JSON.stringify(schemas[name]));
  console.log(`write-schemas: ${file}`);
}
