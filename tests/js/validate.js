// Validate glTF/GLB files with the Khronos glTF Validator; prints one JSON
// report per file: {"file", "errors", "warnings", "messages": [...]}.
const fs = require("fs");
const path = require("path");
const validator = require("gltf-validator");

async function main() {
  for (const file of process.argv.slice(2)) {
    const data = new Uint8Array(fs.readFileSync(file));
    const report = await validator.validateBytes(data, {
      uri: path.basename(file),
      maxIssues: 50,
      externalResourceFunction: (uri) =>
        Promise.resolve(new Uint8Array(fs.readFileSync(path.resolve(path.dirname(file), decodeURIComponent(uri))))),
    });
    const issues = report.issues;
    console.log(JSON.stringify({
      file,
      errors: issues.numErrors,
      warnings: issues.numWarnings,
      messages: issues.messages.map((m) => `${m.severity}:${m.code}:${m.message}:${m.pointer || ""}`),
    }));
  }
}
main().catch((e) => { console.error(e); process.exit(2); });
