// tools/webgl/feature-scenes.mjs DIR BUILD — writes scene folders for the features of SPEC.md §5.11–5.13
// (mip filters, LOD bias and clamp, sRGB texture and target, alpha blending of several draws) into DIR, in the
// layout of `facetex scenes export` (scene.json, meshes, textures, the mip levels `<stem>.mip<k>.png`,
// oracle.png and depth.pfm from `facetex render --scene`), for the WebGL backend's test until the exported
// suite carries such scenes. The levels are written by `facetex-webgl-pack mips` (the library's
// make_mip_chain, §5.11), never by the page. Node built-ins only: the PNGs are written here (zlib, CRC-32).
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import zlib from 'node:zlib';

const [dir, build] = process.argv.slice(2);
if (!dir || !build) {
  process.stderr.write('usage: node tools/webgl/feature-scenes.mjs DIR BUILD\n');
  process.exit(2);
}

const crcTable = Array.from({ length: 256 }, (_, n) => {
  let c = n;
  for (let k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320 ^ (c >>> 1) : c >>> 1;
  return c >>> 0;
});
function crc32(buf) {
  let c = 0xFFFFFFFF;
  for (const b of buf) c = crcTable[(c ^ b) & 255] ^ (c >>> 8);
  return (c ^ 0xFFFFFFFF) >>> 0;
}
function chunk(type, data) {
  const len = Buffer.alloc(4);
  len.writeUInt32BE(data.length);
  const td = Buffer.concat([Buffer.from(type, 'ascii'), data]);
  const crc = Buffer.alloc(4);
  crc.writeUInt32BE(crc32(td));
  return Buffer.concat([len, td, crc]);
}
// An RGBA8 PNG of w x h from px(x, y) -> [r, g, b, a] (row 0 = top).
function png(file, w, h, px) {
  const raw = Buffer.alloc((w * 4 + 1) * h);
  for (let y = 0; y < h; ++y)
    for (let x = 0; x < w; ++x) raw.set(px(x, y), y * (w * 4 + 1) + 1 + x * 4);
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(w, 0);
  ihdr.writeUInt32BE(h, 4);
  ihdr.set([8, 6, 0, 0, 0], 8);
  fs.writeFileSync(file, Buffer.concat([Buffer.from([137, 80, 78, 71, 13, 10, 26, 10]), chunk('IHDR', ihdr),
                                        chunk('IDAT', zlib.deflateSync(raw)), chunk('IEND', Buffer.alloc(0))]));
}

function run(bin, args) {
  const r = spawnSync(path.join(build, bin), args, { encoding: 'utf8' });
  if (r.status !== 0) throw new Error(`${bin} ${args.join(' ')}: ${r.stderr || r.error}`);
}

// A floor 40 x 190 receding from the camera, texcoords 0..4 x 0..19 (minified, so every level is used).
const floor = 'v -20 0 0\nv 20 0 0\nv 20 0 -190\nv -20 0 -190\nvt 0 0\nvt 4 0\nvt 4 19\nvt 0 19\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n';
const floorCam = { width: 53, height: 37, eye: [0, 3, 5], target: [0, 0, -40], up: [0, 1, 0], fovy_deg: 40, near: 0.5, far: 400 };
// A 37 x 23 RGB texture with structure at every scale (odd sizes: the chain drops a last column / row).
const rgbTex = (x, y) => [(x * 37 + y * 11) & 255, ((x ^ y) * 29) & 255, (x * y * 7 + 40) & 255, 255];
// A quad facing the camera and an RGBA texture whose alpha varies (blending).
const quad = 'v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n';
const alphaTex = (x, y) => [(x * 21) & 255, (y * 31) & 255, ((x + y) * 13) & 255, (40 + x * 9 + y * 5) & 255];

const scenes = [
  { name: 'feat_mip_trilinear', filter: 'trilinear' },
  { name: 'feat_mip_nearest_nearest', filter: 'nearest-mipmap-nearest' },
  { name: 'feat_mip_linear_nearest_bias', filter: 'linear-mipmap-nearest', lod_bias: -0.75 },
  { name: 'feat_mip_nearest_linear_clamp', filter: 'nearest-mipmap-linear', min_lod: 0.5, max_lod: 3.25 },
  { name: 'feat_mip_bias_plus1', filter: 'trilinear', lod_bias: 1 },
  { name: 'feat_srgb_texture', filter: 'trilinear', srgb: 'texture' },
  { name: 'feat_srgb_target', filter: 'bilinear', srgb: 'target' },
  { name: 'feat_srgb_both', filter: 'trilinear', srgb: 'both' },
  { name: 'feat_blend', blend: true },
  { name: 'feat_blend_srgb', blend: true, srgb: 'target' },
];

fs.mkdirSync(dir, { recursive: true });
for (const s of scenes) {
  const d = path.join(dir, s.name);
  fs.rmSync(d, { recursive: true, force: true });
  fs.mkdirSync(d);
  const j = {};
  if (s.blend) {
    // Two overlapping textured quads, the second nearer, blended in draw order.
    fs.writeFileSync(path.join(d, 'mesh0.obj'), quad);
    fs.writeFileSync(path.join(d, 'mesh1.obj'), quad);
    png(path.join(d, 'texture0.png'), 13, 11, alphaTex);
    png(path.join(d, 'texture1.png'), 13, 11, (x, y) => alphaTex(12 - x, y));
    j.draws = [{ mesh: 'mesh0.obj', texture: 'texture0.png', model: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -0.3, 0.1, 0, 1] },
               { mesh: 'mesh1.obj', texture: 'texture1.png', model: [0.8, 0.2, 0, 0, -0.2, 0.8, 0, 0, 0, 0, 1, 0, 0.35, -0.1, 0.2, 1] }];
    j.orbit = { yaw: 12, pitch: 8, fov: 40 };
    j.size = [71, 53];
    j.filter = 'bilinear';
    j.blend = 'alpha';
  } else {
    fs.writeFileSync(path.join(d, 'mesh.obj'), floor);
    png(path.join(d, 'texture.png'), 37, 23, rgbTex);
    run('facetex-webgl-pack', ['mips', path.join(d, 'texture.png')]);
    j.mesh = 'mesh.obj';
    j.texture = 'texture.png';
    j.camera = floorCam;
    j.filter = s.filter;
  }
  for (const k of ['lod_bias', 'min_lod', 'max_lod']) if (s[k] !== undefined) j[k] = s[k];
  if (s.srgb) j.srgb = s.srgb;
  j.background = [0, 0, 0, 0];
  const sj = path.join(d, 'scene.json');
  fs.writeFileSync(sj, JSON.stringify(j, null, 2) + '\n');
  run('facetex', ['render', '--scene', sj, '-o', path.join(d, 'oracle.png'), '--depth', path.join(d, 'depth.pfm')]);
}
process.stdout.write(`feature-scenes: ${scenes.length} scenes in ${dir}\n`);
