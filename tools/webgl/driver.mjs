// tools/webgl/driver.mjs — runs the WebGL2 backend (SPEC.md §7.8) in headless Chromium with node's
// built-ins only: it packs each scene with facetex-webgl-pack, serves the page and the jobs from a tiny HTTP
// server on 127.0.0.1 (the page POSTs its pixels back), launches ONE Chromium for all of them, writes every
// output through facetex-webgl-pack (facetex's PNG and PFM writers), and judges them: exact against the
// exported oracle's files byte for byte, native with `facetex verify`.
//
//   node driver.mjs [common] --scene S.json --mode exact|native -o OUT.png [--depth OUT.pfm]
//   node driver.mjs [common] --suite DIR [--suite DIR2 ...] --mode exact|native|both --out OUTDIR [--table T.tsv]
//                   [--expect REF.tsv] [--require-match]
//   common: --build DIR (default: build/ beside tools/), --chromium BIN (default: chromium), --timeout S,
//           --angle swiftshader|gl-egl (the WebGL2 implementation; default swiftshader),
//           --subpixel-bits N|context (the rasterizer's sub-pixel bits for the native verdict, 1..8; default
//           context: the context's GL_SUBPIXEL_BITS, a guaranteed minimum — Mesa reports 4 for llvmpipe, which
//           rasterizes with 8), --subtexel-bits M (its filter precision, 1..8; default 8: WebGL has no query)
// (`facetex verify --subpixel-bits N --subtexel-bits M`, SPEC.md §7.4 "Fewer sub-pixel bits").
//
// Exit: 0 all pass (render: written), 1 a failure, 2 usage, 77 skipped (no chromium, no WebGL2 context, or —
// render only — a scene whose mip level files are missing).
import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '..', '..');

function usage(msg) {
  if (msg) process.stderr.write(`webgl: ${msg}\n`);
  process.stderr.write(
    'usage: tools/webgl/render S.json --mode exact|native -o OUT.png [--depth OUT.pfm] [--build DIR]\n' +
    '       tools/webgl/render-suite DIR --mode exact|native|both --out OUTDIR [--table T.tsv] [--expect REF.tsv]\n' +
    '                                [--require-match] [--build DIR]\n');
  process.exit(2);
}

// The WebGL2 implementations: ANGLE on SwiftShader (Vulkan, bundled with Chromium; the default) or ANGLE on
// the system's EGL + OpenGL ES (Mesa llvmpipe on a machine without a GPU; the GPU's driver on one).
const ANGLE = {
  swiftshader: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  'gl-egl': ['--use-angle=gl-egl', '--ignore-gpu-blocklist'],
};

function parseArgs(argv) {
  const o = { build: path.join(root, 'build'), chromium: process.env.FACETEX_CHROMIUM || 'chromium', timeout: 600 };
  o.angle = 'swiftshader';
  const valued = new Set(['--scene', '--suite', '--mode', '-o', '--depth', '--out', '--table', '--expect', '--build',
                          '--chromium', '--timeout', '--angle', '--subpixel-bits', '--subtexel-bits']);
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    if (a === '--require-match') { o.requireMatch = true; continue; }
    if (!valued.has(a)) usage(`unknown argument ${a}`);
    if (i + 1 >= argv.length) usage(`${a} needs a value`);
    if (a === '--suite') { (o.suites ||= []).push(argv[++i]); o.suite = true; continue; }
    o[a.replace(/^-+/, '')] = argv[++i];
  }
  o.timeout = Number(o.timeout);
  o.subtexelBits = o['subtexel-bits'] === undefined ? 8 : Number(o['subtexel-bits']);
  if (!Number.isInteger(o.subtexelBits) || o.subtexelBits < 1 || o.subtexelBits > 8) usage('--subtexel-bits must be an integer in 1..8');
  o.subpixelBits = o['subpixel-bits'] === undefined || o['subpixel-bits'] === 'context' ? 'context' : Number(o['subpixel-bits']);
  if (o.subpixelBits !== 'context' && (!Number.isInteger(o.subpixelBits) || o.subpixelBits < 1 || o.subpixelBits > 8))
    usage('--subpixel-bits must be context or an integer in 1..8');
  if (!(o.timeout > 0)) usage('--timeout must be a positive number of seconds');
  if (!ANGLE[o.angle]) usage('--angle must be swiftshader or gl-egl');
  if (!!o.scene === !!o.suite) usage('give either --scene or --suite');
  if (o.scene && !['exact', 'native'].includes(o.mode)) usage('--mode must be exact or native');
  if (o.suite && !['exact', 'native', 'both'].includes(o.mode)) usage('--mode must be exact, native or both');
  if (o.scene && !o.o) usage('-o OUT.png is required');
  if (o.suite && !o.out) usage('--out OUTDIR is required');
  return o;
}

function run(bin, args) {
  const r = spawnSync(bin, args, { encoding: 'utf8', maxBuffer: 1 << 26 });
  if (r.error) throw new Error(`${bin}: ${r.error.message}`);
  return r;
}

function haveChromium(bin) {
  const r = spawnSync(bin, ['--version'], { encoding: 'utf8' });
  return r.error ? null : r.stdout.trim();
}

// Serves the page and the jobs, launches Chromium, and resolves with {info, results, errors} when the page
// reports done (or rejects on timeout / early exit of the browser).
async function runBrowser(o, jobs, tmp) {
  const results = new Map(), errors = new Map();
  let info = null;
  const files = { '/': 'page.html', '/page.js': 'page.js', '/shaders.js': 'shaders.js' };
  const types = { html: 'text/html', js: 'text/javascript' };
  let finish;
  const done = new Promise((res) => { finish = res; });
  const server = http.createServer((req, res) => {
    const chunks = [];
    req.on('data', (c) => chunks.push(c));
    req.on('end', () => {
      const body = Buffer.concat(chunks);
      const url = req.url.split('?')[0];
      if (req.method === 'GET' && files[url]) {
        const f = files[url];
        res.writeHead(200, { 'content-type': types[f.split('.').pop()], 'cache-control': 'no-store' });
        res.end(fs.readFileSync(path.join(here, f)));
        return;
      }
      if (req.method === 'GET' && url === '/jobs') {
        res.writeHead(200, { 'content-type': 'application/json' });
        res.end(JSON.stringify(jobs.map((j, id) => ({ id, name: j.name }))));
        return;
      }
      let m;
      if (req.method === 'GET' && (m = url.match(/^\/job\/(\d+)$/)) && jobs[Number(m[1])]) {
        res.writeHead(200, { 'content-type': 'application/octet-stream' });
        res.end(fs.readFileSync(jobs[Number(m[1])].job));
        return;
      }
      if (req.method === 'POST' && (m = url.match(/^\/(result|error)\/(\d+)$/))) {
        (m[1] === 'result' ? results : errors).set(Number(m[2]), body);
        res.end('ok');
        return;
      }
      if (req.method === 'POST' && url === '/done') {
        res.end('ok');
        try { info = JSON.parse(body.toString('utf8')); } catch { info = { error: body.toString('utf8') }; }
        finish();
        return;
      }
      res.writeHead(404);
      res.end();
    });
  });
  await new Promise((res) => server.listen(0, '127.0.0.1', res));
  const port = server.address().port;
  const profile = fs.mkdtempSync(path.join(tmp, 'profile-'));
  const log = fs.openSync(path.join(tmp, 'chromium.log'), 'w');
  // Headless Chromium with WebGL2 on SwiftShader through ANGLE, nothing reaching the network: a fresh
  // profile, no background networking, component updates, sync or first-run work.
  const args = ['--headless=new', '--no-sandbox', ...ANGLE[o.angle],
                '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run',
                '--no-default-browser-check', '--disable-extensions', '--mute-audio', `--user-data-dir=${profile}`,
                `http://127.0.0.1:${port}/`];
  const child = spawn(o.chromium, args, { stdio: ['ignore', log, log], detached: true });
  let exited = false;
  const exit = new Promise((res) => child.on('exit', (code) => { exited = true; res(code); }));
  let timer;
  const timeout = new Promise((res) => { timer = setTimeout(res, o.timeout * 1000, 'timeout'); });
  const how = await Promise.race([done.then(() => 'done'), exit.then(() => 'exit'), timeout]);
  clearTimeout(timer);
  // Stop the browser we started: its process group (detached: the group is its own).
  if (!exited) {
    try { process.kill(-child.pid, 'SIGTERM'); } catch { /* already gone */ }
    const t = setTimeout(() => { try { process.kill(-child.pid, 'SIGKILL'); } catch { /* gone */ } }, 5000);
    await exit;
    clearTimeout(t);
  }
  server.close();
  fs.closeSync(log);
  fs.rmSync(profile, { recursive: true, force: true });
  if (how !== 'done') {
    const tail = fs.readFileSync(path.join(tmp, 'chromium.log'), 'utf8').split('\n').slice(-15).join('\n');
    throw new Error(`chromium ${how === 'exit' ? 'exited before the page finished' : `did not finish in ${o.timeout} s`}:\n${tail}`);
  }
  return { info, results, errors };
}

function fmt3g(v) {
  // C's %.3g for the table (the GL harness's format).
  if (v === 0) return '0';
  const e = Math.floor(Math.log10(Math.abs(v)));
  let s = e < -4 || e >= 3 ? v.toExponential(2) : v.toPrecision(3);
  if (s.includes('e')) {
    let [m, x] = s.split('e');
    if (m.includes('.')) m = m.replace(/0+$/, '').replace(/\.$/, '');
    const n = Number(x);
    s = `${m}e${n < 0 ? '-' : '+'}${String(Math.abs(n)).padStart(2, '0')}`;
  } else if (s.includes('.')) {
    s = s.replace(/0+$/, '').replace(/\.$/, '');
  }
  return s;
}

const COLUMNS = ['scene', 'mode', 'covered', 'coverage_mismatch', 'max_diff_covered', 'covered_over_1',
                 'outside_interval', 'delta_max', 'delta_over_1', 'eps_needed_px', 'pixels_differing', 'psnr_db',
                 'depth_max_diff', 'result'];

// A row's verdict columns (scene, mode, covered, coverage_mismatch, outside_interval, result) must equal the
// reference's; a native row's other columns are statistics of the driver's output, which llvmpipe's JIT makes
// with other code on another host CPU (same renderer string): a difference there is a note. Exact rows: every
// column. (The same rule as tools/gl/oracle_main.cpp's same_verdict.)
function sameVerdict(a, b) {
  const fa = a.split('\t'), fb = b.split('\t');
  if (fa.length !== 14 || fb.length !== 14 || fa[1] !== 'native' || fb[1] !== 'native') return false;
  return [0, 1, 2, 3, 6, 13].every((c) => fa[c] === fb[c]);
}

function readTable(file) {
  const meta = {}, rows = new Map();
  for (const line of fs.readFileSync(file, 'utf8').split('\n')) {
    if (!line) continue;
    if (line.startsWith('# ')) {
      const [k, v] = line.slice(2).split('\t');
      if (v !== undefined) meta[k] = v;
      continue;
    }
    const f = line.split('\t');
    if (f[0] === 'scene') continue;
    rows.set(`${f[0]}\t${f[1]}`, line);
  }
  return { meta, rows };
}

async function main() {
  const o = parseArgs(process.argv.slice(2));
  const pack = path.join(o.build, 'facetex-webgl-pack'), facetex = path.join(o.build, 'facetex');
  for (const b of [pack, facetex]) if (!fs.existsSync(b)) { process.stderr.write(`webgl: ${b} is not built\n`); process.exit(1); }
  for (const d of o.suites || []) if (!fs.existsSync(d)) usage(`${d}: no such folder`);
  const browser = haveChromium(o.chromium);
  if (!browser) {
    process.stderr.write(`webgl: skipped: ${o.chromium} is not installed (apt-get install -y chromium)\n`);
    process.exit(77);
  }
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'facetex-webgl-'));
  try {
    // The tasks: one per scene and mode.
    const tasks = [];
    if (o.scene) {
      tasks.push({ name: path.basename(path.dirname(path.resolve(o.scene))), scene: o.scene, mode: o.mode, png: o.o,
                   pfm: o.depth || null, against: null });
    } else {
      fs.mkdirSync(o.out, { recursive: true });
      const modes = o.mode === 'both' ? ['exact', 'native'] : [o.mode];
      const scenes = [];
      for (const s of o.suites)
        for (const n of fs.readdirSync(s).sort()) if (fs.existsSync(path.join(s, n, 'scene.json'))) scenes.push([n, path.join(s, n)]);
      for (const [n, dir] of scenes) {
        const wire = /"wireframe"\s*:\s*true/.test(fs.readFileSync(path.join(dir, 'scene.json'), 'utf8'));
        for (const m of modes) {
          if (m === 'native' && wire) continue;  // exact only, as in the GL harness (verify refuses them)
          tasks.push({ name: n, scene: path.join(dir, 'scene.json'), mode: m, png: path.join(o.out, `${n}.${m}.png`),
                       pfm: path.join(o.out, `${n}.${m}.pfm`), against: dir });
        }
      }
    }
    const jobs = [];
    const t0 = Date.now();
    for (const t of tasks) {
      t.job = path.join(tmp, `job-${jobs.length}-${t.mode}.bin`);
      const r = run(pack, ['pack', t.scene, '--mode', t.mode, '-o', t.job]);
      if (r.status === 77) { t.skip = r.stderr.trim(); process.stderr.write(r.stderr); continue; }
      if (r.status !== 0) { t.error = r.stderr.trim() || `facetex-webgl-pack exit ${r.status}`; t.status = r.status; continue; }
      t.id = jobs.length;
      jobs.push(t);
    }
    // The arithmetic self-test runs first in every launch (SPEC.md §7.8): 1/x, a/b, sqrt and int64 -> float
    // of the exact shader against the CPU's IEEE operations.
    let selftest = null;
    if (jobs.length && o.mode !== 'native') {
      selftest = { name: 'self-test', mode: 'selftest', job: path.join(tmp, 'selftest.bin'), id: jobs.length };
      const r = run(pack, ['selftest', '-o', selftest.job]);
      if (r.status !== 0) throw new Error(`facetex-webgl-pack selftest: ${r.stderr}`);
      jobs.unshift(selftest);
      jobs.forEach((j, i) => { j.id = i; });
    }
    const tPack = Date.now();
    const { info, results, errors } = jobs.length ? await runBrowser(o, jobs, tmp) : { info: {}, results: new Map(), errors: new Map() };
    const tBrowser = Date.now();
    if (info && info.error) {
      process.stderr.write(`webgl: skipped: no usable WebGL2 context in ${browser}: ${info.error}\n`);
      return 77;
    }
    if (info && info.times) {
      // Where the browser's time went (the page's own clock, per job: fetch, upload, draw, read-back, post).
      const slow = [...info.times].sort((a, b) => b[1] - a[1]).slice(0, 3).map(([id, ms]) => `${jobs[id].name} ${jobs[id].mode} ${ms} ms`);
      const sum = info.times.reduce((a, t) => a + t[1], 0);
      process.stderr.write(`webgl: page: programs linked in ${info.link_ms} ms, ${info.times.length} jobs in ${sum} ms (slowest: ${slow.join(', ')})\n`);
    }
    // The context's sub-pixel bits decide the native verdict's coverage rule (8 or more: §7.4's identical coverage).
    const contextBits = info && Number.isInteger(info.subpixel_bits) ? Math.max(1, Math.min(8, info.subpixel_bits)) : 8;
    const subpixelBits = o.subpixelBits === 'context' ? contextBits : o.subpixelBits;
    const precisionArgs = ['--subpixel-bits', String(subpixelBits), '--subtexel-bits', String(o.subtexelBits)];
    // Outputs and verdicts.
    let failed = 0;
    let selfReport = null;
    if (selftest) {
      const res = results.get(selftest.id);
      if (!res) {
        const e = errors.get(selftest.id);
        throw new Error(`the page's self-test failed: ${e ? e.toString('utf8') : 'no result'}`);
      }
      const rf = path.join(tmp, 'selftest-result.bin');
      fs.writeFileSync(rf, res);
      const c = run(pack, ['selftest-check', rf]);
      selfReport = (c.stdout || c.stderr).trim();
      process.stderr.write(`webgl: ${selfReport}\n`);
      if (c.status !== 0) failed++;
    }
    const rows = [];
    for (const t of tasks) {
      if (t.skip || t.error) {
        if (t.error) { process.stderr.write(`${t.error}\n`); failed++; }
        rows.push([t.name, t.mode, '-', '-', '-', '-', '-', '-', '-', '-', '-', '-', '-', t.skip ? 'skip' : 'error']);
        continue;
      }
      const res = results.get(t.id);
      if (!res) {
        const e = errors.get(t.id);
        process.stderr.write(`webgl: ${t.name} ${t.mode}: the page failed: ${e ? e.toString('utf8') : 'no result'}\n`);
        failed++;
        rows.push([t.name, t.mode, '-', '-', '-', '-', '-', '-', '-', '-', '-', '-', '-', 'error']);
        continue;
      }
      const rf = path.join(tmp, `result-${t.id}.bin`);
      fs.writeFileSync(rf, res);
      const wargs = ['write', rf, '-o', t.png];
      if (t.pfm) wargs.push('--depth', t.pfm);
      if (t.against) wargs.push('--against', t.against);
      const w = run(pack, wargs);
      if (w.status !== 0) { process.stderr.write(w.stderr); failed++; continue; }
      if (!t.against) continue;  // render: written, not judged
      const c = JSON.parse(w.stdout);
      const psnr = c.psnr_db === 'inf' ? 'inf' : c.psnr_db.toFixed(2);
      if (t.mode === 'exact') {
        const ok = c.png_identical && c.pfm_identical;
        if (!ok) { failed++; process.stderr.write(`webgl: ${t.name}: exact mode differs from the oracle (${c.pixels_differing} pixels, depth ${c.pfm_identical ? 'identical' : 'differs'})\n`); }
        rows.push([t.name, 'exact', c.covered, c.coverage_mismatch, c.max_diff_covered, c.covered_over_1, '-', '-', '-', '-',
                   c.pixels_differing, psnr, fmt3g(c.depth_max_diff), ok ? 'pass' : 'FAIL']);
      } else {
        const v = run(facetex, ['verify', t.scene, t.png, '--depth', t.pfm, ...precisionArgs, '--json']);
        let j;
        try { j = JSON.parse(v.stdout); } catch { j = null; }
        if (!j) { failed++; process.stderr.write(`webgl: ${t.name}: facetex verify: ${v.stderr}`); continue; }
        const ok = j.result === 'pass' && v.status === 0;
        if (!ok) { failed++; process.stderr.write(`webgl: ${t.name}: native mode fails facetex verify (${j.failing} failing pixels)\n`); }
        const dl = (x) => (x === null || x === undefined ? '-' : `${fmt3g(x)}${j.delta_unit}`);
        const need = typeof j.eps_needed_px === 'number' ? fmt3g(j.eps_needed_px) : String(j.eps_needed_px);
        rows.push([t.name, 'native', j.covered, j.coverage_mismatch, j.max_diff_covered, j.covered_over_1,
                   j.outside_interval, j.delta_unit ? dl(j.delta_max) : '-', j.delta_unit ? dl(j.delta_over_1) : '-', need,
                   c.pixels_differing, psnr, fmt3g(j.depth_max_diff), ok ? 'pass' : 'FAIL']);
      }
    }
    const tEnd = Date.now();
    if (o.scene) {
      const t = tasks[0];
      if (t.skip) return 77;
      if (t.error) return t.status === 2 ? 2 : 1;  // the packer's usage refusal (native wireframe) stays 2
      return failed ? 1 : 0;
    }
    // The table (the shape of reference/gl-llvmpipe.tsv).
    const renderer = (info && info.renderer) || '?';
    const version = browser.replace(/^Chromium\s+/, '').split(/\s+/)[0];
    let text = '# tools/webgl: CPU oracle (facetex render) vs the WebGL2 backend in headless Chromium\n' +
      '# native: coverage mismatches 0; every covered pixel within +-1 of the oracle\'s lookups over its texcoord neighbourhood (SPEC.md 7.4, facetex verify); exact: identical PNG and PFM bytes\n' +
      `# WEBGL_RENDERER\t${renderer}\n# CHROMIUM\t${version}\n` + (selfReport ? `# ${selfReport}\n` : '') +
      (tasks.some((t) => t.mode === 'native')
        ? `# PRECISION\tnative verdict with --subpixel-bits ${subpixelBits} (${o.subpixelBits === 'context' ? 'the context\'s SUBPIXEL_BITS' : `stated; the context reports ${contextBits}`}) --subtexel-bits ${o.subtexelBits} (stated)\n`
        : '') +
      COLUMNS.join('\t') + '\n';
    for (const r of rows) text += r.join('\t') + '\n';
    const table = o.table || path.join(o.out, 'webgl-chromium.tsv');
    fs.writeFileSync(table, text);
    process.stdout.write(text);
    process.stdout.write(`webgl: ${tasks.length} renders (${rows.filter((r) => r[13] === 'pass').length} pass); ` +
      `pack ${((tPack - t0) / 1000).toFixed(1)} s, chromium ${((tBrowser - tPack) / 1000).toFixed(1)} s, ` +
      `write+verify ${((tEnd - tBrowser) / 1000).toFixed(1)} s; table ${table}\n`);
    if (o.expect) {
      const ref = readTable(o.expect), got = readTable(table);
      const same = ref.meta.WEBGL_RENDERER === got.meta.WEBGL_RENDERER && ref.meta.CHROMIUM === got.meta.CHROMIUM;
      if (!same) {
        process.stdout.write(`webgl: ${o.expect}: not compared (made by ${ref.meta.WEBGL_RENDERER} / Chromium ${ref.meta.CHROMIUM}; ` +
          `this is ${got.meta.WEBGL_RENDERER} / Chromium ${got.meta.CHROMIUM})\n`);
        if (o.requireMatch) failed++;
      } else {
        let diff = 0, noted = 0;
        // Only the modes this run made: a reference may hold rows of both.
        // A scene this run did not have (the shared-data scenes without ../shared/data) is listed, not failed.
        const ran = new Set(o.mode === 'both' ? ['exact', 'native'] : [o.mode]);
        const here = new Set(tasks.map((t) => t.name)), absent = new Set();
        for (const [k, line] of ref.rows) {
          if (!ran.has(k.split('\t')[1])) continue;
          if (!here.has(k.split('\t')[0])) { absent.add(k.split('\t')[0]); continue; }
          const g = got.rows.get(k);
          if (g === line) continue;
          if (g !== undefined && sameVerdict(line, g)) {
            noted++;
            process.stdout.write(`webgl: ${o.expect}: native statistics differ (note: this host's driver code; the verdict columns are equal):\n  expected ${line}\n  got      ${g}\n`);
            continue;
          }
          diff++;
          process.stdout.write(`webgl: ${o.expect}: row differs:\n  expected ${line}\n  got      ${g ?? '(missing)'}\n`);
        }
        for (const [k, line] of got.rows) if (!ref.rows.has(k)) { diff++; process.stdout.write(`webgl: ${o.expect}: row not in the reference: ${line}\n`); }
        if (absent.size) process.stdout.write(`webgl: ${o.expect}: not in this run: ${[...absent].join(', ')}\n`);
        if (diff) failed++;
        else process.stdout.write(`webgl: ${o.expect}: every row equal${noted ? ` but for ${noted} native rows' statistics` : ''}\n`);
      }
    }
    return failed ? 1 : 0;
  } finally {
    fs.rmSync(tmp, { recursive: true, force: true });
  }
}

main().then((code) => process.exit(code), (e) => { process.stderr.write(`webgl: error: ${e.message}\n`); process.exit(1); });
