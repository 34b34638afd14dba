// The Khronos glTF validator over a list of files, in one Node.js process.
// usage: NODE_PATH=.../node_modules node validate.js LIST > RESULTS.tsv
// LIST: one file per line. RESULTS: one line per file: FILE, the number of errors (severity 0;
// -1 when the validator itself failed), and the error codes with their JSON pointers.
// External resources resolve as onyx resolves them (scenes/gltf_validate.hpp): relative to the
// file's folder, an absolute path or a file:// URI, percent-decoded; what is not a regular file
// is refused (the validator would read /dev/zero forever). JSON nested deeper than 1,000 levels
// is not handed to the validator (its own stack overflows, uncaught, and ends the process): it
// counts as failed (-1).
const fs = require('fs');
const path = require('path');
const url = require('url');
const validator = require('gltf-validator');

function resolve(dir, uri) {
  if (/^file:/i.test(uri)) return url.fileURLToPath(uri);
  const p = decodeURIComponent(uri.split(/[?#]/)[0]);
  return path.isAbsolute(p) ? p : path.join(dir, p);
}

// The nesting depth of JSON text (strings and escapes respected).
function depth(bytes) {
  let d = 0, max = 0, inString = false;
  for (let i = 0; i < bytes.length; ++i) {
    const c = bytes[i];
    if (inString) {
      if (c === 0x5c) ++i;
      else if (c === 0x22) inString = false;
    } else if (c === 0x22) inString = true;
    else if (c === 0x5b || c === 0x7b) max = Math.max(max, ++d);
    else if (c === 0x5d || c === 0x7d) --d;
  }
  return max;
}

(async () => {
  const files = fs.readFileSync(process.argv[2], 'utf8').split('\n').filter((l) => l.length > 0);
  for (const file of files) {
    const dir = path.dirname(file);
    let line;
    try {
      const data = new Uint8Array(fs.readFileSync(file));
      const nesting = depth(data);
      if (nesting > 1000) {
        process.stdout.write([file, -1, `not validated: JSON nested ${nesting} levels`].join('\t') + '\n');
        continue;
      }
      const report = await validator.validateBytes(data, {
        uri: path.basename(file),
        maxIssues: 0,
        externalResourceFunction: (uri) => new Promise((ok, fail) => {
          let p;
          try {
            p = resolve(dir, uri);
            if (!fs.statSync(p).isFile()) return fail(`${p}: not a regular file`);
          } catch (e) {
            return fail(e.toString());
          }
          fs.readFile(p, (err, d) => (err ? fail(err.toString()) : ok(new Uint8Array(d))));
        }),
      });
      const errors = report.issues.messages.filter((m) => m.severity === 0);
      line = [file, report.issues.numErrors, errors.slice(0, 4).map((m) => `${m.code}@${m.pointer || '/'}`).join(' ')];
    } catch (e) {
      line = [file, -1, `validator failed: ${String(e).split('\n')[0].slice(0, 200)}`];
    }
    process.stdout.write(line.join('\t') + '\n');
  }
})();
