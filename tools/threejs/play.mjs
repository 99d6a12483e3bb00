#!/usr/bin/env node
// Plays a .glb/.gltf the way a three.js app does (GLTFLoader.parse, AnimationMixer) in plain Node
// and prints JSON: per clip, per time, per animated node its local translation, rotation (x, y, z, w),
// scale and morph weights. The CLI tests compare this with `gltf-bake sample` (a client nobody here
// wrote, issue 10).
//
//   node play.mjs FILE [--times T1,T2,... | --fps N] [--animation INDEX]...
//   node play.mjs --jobs JOBS.json     (or - for standard input)
//
// --fps N samples every clip at start + k / N (k counted, no drift) plus its end; the default is
// --fps 30. Times are seconds on the file's own timeline. --jobs plays many files in one process
// (the tests play hundreds): JOBS is a JSON list of {"file", "times"?, "fps"?, "animations"?}, and
// the answer is one JSON line per job, in order; a job that fails gives {"file", "error"}.
//
// Node has no DOM, so before parsing: images, textures and samplers are removed and every
// material's *Texture reference with them (animation never reads them); Draco primitives lose the
// extension (their attribute accessors have no bufferView, so three fills them with zeros:
// geometry is not what this measures); every bufferView is served from bytes this script reads
// itself (GLB BIN chunk, data URIs, files beside FILE), so three never fetches anything.
//
// Playback: each clip gets its own mixer and action, LoopOnce with clampWhenFinished. three's
// default LoopRepeat wraps the time at exactly the clip's duration, so t = end would play the first
// frame; glTF clamps at the ends, which LoopOnce + clamp is. Before each time the action is reset
// (a clamped, finished action is paused and setTime would not move it). Every node gets its rest
// pose back before each clip, never between times: three's PropertyMixer writes a node only when
// the mixed value changed since its last write, so a pose restored behind its back would stick.
import fs from 'node:fs';
import path from 'node:path';
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const STRIPPED_EXTENSIONS = ['KHR_draco_mesh_compression', 'KHR_texture_basisu', 'EXT_texture_webp', 'EXT_texture_avif',
  'KHR_texture_transform'];

function fail(message) {
  process.stderr.write(`play.mjs: ${message}\n`);
  process.exit(1);
}

class PlayError extends Error {}

function parseArgs(argv) {
  const args = { file: null, jobs: null, times: null, fps: 30, animations: [] };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const value = () => {
      if (i + 1 >= argv.length) fail(`${a} needs a value`);
      return argv[++i];
    };
    if (a === '--times') {
      args.times = value().split(',').map(Number);
      if (args.times.some((t) => !Number.isFinite(t))) fail('--times needs numbers');
    } else if (a === '--fps') {
      args.fps = Number(value());
      if (!(args.fps > 0)) fail('--fps needs a positive number');
    } else if (a === '--animation') {
      args.animations.push(Number(value()));
    } else if (a === '--jobs') {
      args.jobs = value();
    } else if (args.file === null && !a.startsWith('--')) {
      args.file = a;
    } else {
      fail(`unknown argument '${a}'`);
    }
  }
  if ((args.file === null) === (args.jobs === null))
    fail('usage: play.mjs FILE [--times T1,T2,... | --fps N] [--animation INDEX]... | play.mjs --jobs JOBS.json');
  return args;
}

// The document's JSON and the bytes of each buffer (glTF 2.0, 4.4: GLB chunks; 3.6.1: buffer URIs).
function readDocument(file) {
  const data = fs.readFileSync(file);
  let json, bin = null;
  if (data.length >= 12 && data.toString('latin1', 0, 4) === 'glTF') {
    const jsonLength = data.readUInt32LE(12);
    json = JSON.parse(data.toString('utf8', 20, 20 + jsonLength));
    const at = 20 + jsonLength;
    if (at + 8 <= data.length) bin = data.subarray(at + 8, at + 8 + data.readUInt32LE(at));
  } else {
    json = JSON.parse(data.toString('utf8'));
  }
  const folder = path.dirname(path.resolve(file));
  const buffers = (json.buffers || []).map((b, i) => {
    if (b.uri === undefined) {
      if (i !== 0 || bin === null) throw new PlayError(`${file}: buffers[${i}] has no uri and no GLB BIN chunk`);
      return bin;
    }
    if (b.uri.startsWith('data:')) return Buffer.from(b.uri.slice(b.uri.indexOf(',') + 1), 'base64');
    return fs.readFileSync(path.join(folder, decodeURIComponent(b.uri)));
  });
  return { json, buffers };
}

function stripTextureReferences(value) {
  if (Array.isArray(value)) {
    value.forEach(stripTextureReferences);
  } else if (value && typeof value === 'object') {
    for (const key of Object.keys(value)) {
      if (key.endsWith('Texture')) delete value[key];
      else stripTextureReferences(value[key]);
    }
  }
}

function stripForNode(json) {
  delete json.images;
  delete json.textures;
  delete json.samplers;
  (json.materials || []).forEach(stripTextureReferences);
  for (const mesh of json.meshes || []) {
    for (const p of mesh.primitives || []) {
      if (p.extensions) delete p.extensions.KHR_draco_mesh_compression;
    }
  }
  for (const key of ['extensionsUsed', 'extensionsRequired']) {
    if (json[key]) json[key] = json[key].filter((e) => !STRIPPED_EXTENSIONS.includes(e));
  }
}

// A GLTFLoader plugin that answers every bufferView from bytes already read (no fetch in Node for
// files, and no dependence on the loader's own GLB or data URI handling).
function diskBuffers(buffers) {
  return (parser) => ({
    name: 'gltf_bake_disk_buffers',
    loadBufferView(index) {
      const view = parser.json.bufferViews[index];
      const buffer = buffers[view.buffer];
      const start = view.byteOffset || 0;
      const bytes = buffer.subarray(start, start + view.byteLength);
      return Promise.resolve(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength));
    },
  });
}

function nodeObjects(gltf) {
  const byIndex = new Map();
  gltf.scene.traverse((object) => {
    const mapping = gltf.parser.associations.get(object);
    if (mapping && mapping.nodes !== undefined && !byIndex.has(mapping.nodes)) byIndex.set(mapping.nodes, object);
  });
  return byIndex;
}

function morphMesh(object) {
  if (object.morphTargetInfluences) return object;
  return object.children.find((c) => c.isMesh && c.morphTargetInfluences) || null;
}

function pose(object) {
  const mesh = morphMesh(object);
  return {
    translation: object.position.toArray(),
    rotation: object.quaternion.toArray(),
    scale: object.scale.toArray(),
    weights: mesh ? Array.from(mesh.morphTargetInfluences) : [],
  };
}

function clipTimes(job, animation, json) {
  if (job.times) return job.times;
  // The clip's own key range, from the sampler inputs' min/max (required by glTF).
  let start = Infinity, end = -Infinity;
  for (const s of animation.samplers) {
    const a = json.accessors[s.input];
    start = Math.min(start, a.min[0]);
    end = Math.max(end, a.max[0]);
  }
  const fps = job.fps || 30;
  const times = [];
  for (let k = 0; start + k / fps < end; k++) times.push(start + k / fps);
  times.push(end);
  return times;
}

async function play(job) {
  const { json, buffers } = readDocument(job.file);
  const original = JSON.parse(JSON.stringify(json));
  stripForNode(json);
  const loader = new GLTFLoader();
  loader.register(diskBuffers(buffers));
  const warnings = [];
  const warn = console.warn;
  console.warn = (...m) => warnings.push(m.join(' '));
  try {
    const gltf = await loader.parseAsync(JSON.stringify(json), path.dirname(path.resolve(job.file)) + '/');
    return { file: job.file, three: THREE.REVISION, warnings, clips: playClips(job, gltf, original) };
  } finally {
    console.warn = warn;
  }
}

function playClips(job, gltf, original) {
  const objects = nodeObjects(gltf);
  const rest = new Map();
  for (const [, object] of objects) {
    const mesh = morphMesh(object);
    rest.set(object, [object.position.clone(), object.quaternion.clone(), object.scale.clone(),
      mesh ? Array.from(mesh.morphTargetInfluences) : []]);
  }
  const restore = () => {
    for (const [object, [p, q, s, w]] of rest) {
      object.position.copy(p);
      object.quaternion.copy(q);
      object.scale.copy(s);
      const mesh = morphMesh(object);
      if (mesh) w.forEach((v, i) => { mesh.morphTargetInfluences[i] = v; });
    }
  };

  const clips = [];
  const animations = original.animations || [];
  const wanted = job.animations && job.animations.length ? job.animations : animations.map((_, i) => i);
  for (const a of wanted) {
    const animation = animations[a];
    if (!animation) throw new PlayError(`${job.file}: no animation ${a}`);
    const clip = gltf.animations[a];
    const targets = [...new Set(animation.channels.map((c) => c.target.node).filter((n) => n !== undefined))]
      .sort((x, y) => x - y);
    restore();
    const mixer = new THREE.AnimationMixer(gltf.scene);
    const action = mixer.clipAction(clip);
    action.setLoop(THREE.LoopOnce, 1);
    action.clampWhenFinished = true;
    action.play();
    const samples = [];
    for (const t of clipTimes(job, animation, original)) {
      action.reset();
      mixer.setTime(t);
      samples.push({
        time: t,
        nodes: targets.map((n) => {
          const object = objects.get(n);
          return { index: n, name: original.nodes[n].name ?? '', ...(object ? pose(object) : { missing: true }) };
        }),
      });
    }
    action.stop();
    mixer.uncacheRoot(gltf.scene);
    clips.push({ index: a, name: animation.name ?? '', duration: clip.duration, samples });
  }
  return clips;
}

async function main() {
  const args = parseArgs(process.argv.slice(2));
  if (args.file !== null) {
    try {
      process.stdout.write(JSON.stringify(await play(args)) + '\n');
    } catch (e) {
      fail(e instanceof PlayError ? e.message : `${args.file}: ${e.message}`);
    }
    return;
  }
  const jobs = JSON.parse(fs.readFileSync(args.jobs === '-' ? 0 : args.jobs, 'utf8'));
  for (const job of jobs) {
    let answer;
    try {
      answer = await play(job);
    } catch (e) {
      answer = { file: job.file, error: e instanceof PlayError ? e.message : `${job.file}: ${e.message}` };
    }
    process.stdout.write(JSON.stringify(answer) + '\n');
  }
}

main().catch((e) => fail(e.stack || String(e)));
