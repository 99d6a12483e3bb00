#!/usr/bin/env node
// Runs the Khronos glTF-Validator over each FILE and exits non-zero on any error.
//   node validate.mjs [--json] [--baseline SOURCE] FILE...
// Prints one line per issue ("FILE: SEVERITY CODE at POINTER: message"), infos and hints included
// only with --verbose. With --baseline SOURCE, a warning whose code SOURCE does not already draw
// also fails the run (a bake must add no warning the input did not have), and an error that SOURCE
// already has with the same code at the same JSON pointer outside /animations is reported but
// tolerated: it sits in data the bake must keep byte for byte (e.g. a mesh's skin weights). --json prints one JSON
// object per file on stdout ({file, errors, warnings, codes}) for tests to read.
// Install once with `npm ci --prefix tools/validator`.
import fs from 'node:fs';
import path from 'node:path';
import validator from 'gltf-validator';

const SEVERITY = ['ERROR', 'WARNING', 'INFO', 'HINT'];
const MAX_LINES = 20;

async function validate(file) {
  const bytes = file === '-' ? fs.readFileSync(0) : fs.readFileSync(file);
  const dir = file === '-' ? process.cwd() : path.dirname(path.resolve(file));
  return validator.validateBytes(new Uint8Array(bytes), {
    uri: file,
    maxIssues: 0,
    writeTimestamp: false,
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        fs.readFile(path.resolve(dir, decodeURIComponent(uri)), (err, data) => {
          if (err) reject(err.toString());
          else resolve(new Uint8Array(data));
        });
      }),
  });
}

function codesOf(report, severity) {
  const codes = new Set();
  for (const m of report.issues.messages) if (m.severity === severity) codes.add(m.code);
  return codes;
}

async function main(argv) {
  let json = false, verbose = false, baseline = null;
  const files = [];
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === '--json') json = true;
    else if (a === '--verbose' || a === '-v') verbose = true;
    else if (a === '--baseline') baseline = argv[++i];
    else if (a === '--help' || a === '-h') {
      console.log('usage: validate.mjs [--json] [--verbose] [--baseline SOURCE] FILE...');
      return 0;
    } else files.push(a);
  }
  if (files.length === 0 || baseline === undefined) {
    console.error('usage: validate.mjs [--json] [--verbose] [--baseline SOURCE] FILE...');
    return 2;
  }

  let allowed = new Set();
  const inherited = new Set();
  if (baseline) {
    const base = await validate(baseline);
    allowed = codesOf(base, 1);
    for (const m of base.issues.messages)
      if (m.severity === 0 && !(m.pointer ?? '').startsWith('/animations')) inherited.add(`${m.code} ${m.pointer}`);
  }

  let failed = 0;
  for (const file of files) {
    let report;
    try {
      report = await validate(file);
    } catch (e) {
      console.error(`${file}: cannot validate: ${e}`);
      failed++;
      continue;
    }
    const msgs = report.issues.messages;
    let bad = false;
    let printed = 0, hidden = 0, tolerated = 0;
    for (const m of msgs) {
      const newWarning = baseline && m.severity === 1 && !allowed.has(m.code);
      if (newWarning) bad = true;
      if (m.severity === 0) {
        if (baseline && !(m.pointer ?? '').startsWith('/animations') && inherited.has(`${m.code} ${m.pointer}`)) {
          tolerated++;
          if (!verbose) continue;
        } else {
          bad = true;
        }
      }
      // Without --verbose: errors and new warnings only, and not thousands of them.
      const show = verbose || m.severity === 0 || newWarning || (!baseline && m.severity === 1);
      if (!show) continue;
      if (!verbose && printed >= MAX_LINES) { hidden++; continue; }
      const tag = newWarning ? ' (new: not in the baseline)' : '';
      console.error(`${file}: ${SEVERITY[m.severity]} ${m.code} at ${m.pointer ?? ''}: ${m.message}${tag}`);
      printed++;
    }
    if (hidden > 0) console.error(`${file}: ... and ${hidden} more (--verbose shows all)`);
    if (tolerated > 0) console.error(`${file}: ${tolerated} error(s) already in the baseline's kept data, tolerated`);
    if (json) {
      const codes = {};
      for (const m of msgs) codes[m.code] = (codes[m.code] ?? 0) + 1;
      console.log(JSON.stringify({ file, errors: report.issues.numErrors, inherited_errors: tolerated,
                                   warnings: report.issues.numWarnings, codes }));
    }
    if (bad) failed++;
  }
  return failed > 0 ? 1 : 0;
}

process.exitCode = await main(process.argv.slice(2));
