#!/usr/bin/env bash
# Validates every scenes/data/*.gltf (the bundled suite) and scenes/data/plain/*.gltf (the
# plain-glTF corpus) with the Khronos glTF validator (npm package gltf-validator).
# usage: validate_scenes.sh [SOURCE_DIR] [BUILD_DIR]
# The package is installed once into BUILD_DIR/npm. One line per file, then each warning; non-zero
# exit if any file has an error (warnings, infos and hints are counted but do not fail; VERBOSE=1
# lists them all).
set -euo pipefail
SRC="${1:-$(cd "$(dirname "$0")/.." && pwd)}"
BUILD_DIR="${2:-${BUILD_DIR:-$SRC/build}}"
NPM_DIR="$BUILD_DIR/npm"
# shellcheck source=support/gltf_validator.sh
source "$(dirname "$0")/support/gltf_validator.sh"
ensure_gltf_validator "$NPM_DIR"
shopt -s nullglob
suite=("$SRC"/scenes/data/*.gltf)
plain=("$SRC"/scenes/data/plain/*.gltf)
if [ ${#suite[@]} -eq 0 ] || [ ${#plain[@]} -eq 0 ]; then
  echo "no scenes/data/*.gltf or no scenes/data/plain/*.gltf under $SRC" >&2
  exit 1
fi
files=("${suite[@]}" "${plain[@]}")
NODE_PATH="$NPM_DIR/node_modules" node - "${files[@]}" <<'JS'
const fs = require('fs');
const path = require('path');
const validator = require('gltf-validator');
(async () => {
  let failed = 0;
  for (const file of process.argv.slice(2)) {
    const data = new Uint8Array(fs.readFileSync(file));
    const dir = path.dirname(file);
    try {
      const report = await validator.validateBytes(data, {
        uri: path.basename(file),
        maxIssues: 0,
        externalResourceFunction: (uri) => new Promise((resolve, reject) => {
          fs.readFile(path.join(dir, decodeURIComponent(uri)), (err, d) => err ? reject(err.toString()) : resolve(new Uint8Array(d)));
        }),
      });
      const is = report.issues;
      console.log(`${path.relative(path.join(dir, path.basename(dir) === 'plain' ? '..' : ''), file)}: ${is.numErrors} errors, ${is.numWarnings} warnings, ${is.numInfos} infos, ${is.numHints} hints`);
      for (const m of is.messages) {
        if (m.severity <= (process.env.VERBOSE ? 3 : 1)) console.log(`  ${['error', 'warning', 'info', 'hint'][m.severity]} ${m.code} ${m.pointer || ''}: ${m.message}`);
      }
      if (is.numErrors > 0) failed++;
    } catch (e) {
      console.log(`${file}: validator failed: ${e}`);
      failed++;
    }
  }
  process.exit(failed ? 1 : 0);
})();
JS
