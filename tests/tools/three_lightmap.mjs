// The three.js recipe of docs/outputs.md ("Using the lightmaps in three.js"), run in node on a
// real bake: GLTFLoader reads scene.glb, every mesh with TEXCOORD_1 finds its page through the
// RADIOSITY_lightmap extension, the page's EXR (three's EXRLoader) and its RGBM PNG (decoded
// here with node's zlib, not by the program that wrote it) agree within the RGBM bound, and
// three's lightmap shader chunk still has the line the RGBM recipe patches.
// Usage: node tests/tools/three_lightmap.mjs BAKE_DIR
// Exit 0: passed; 1: a check failed; 2: bad usage or I/O; 77: three is not installed.
import { readFile } from 'node:fs/promises';
import { existsSync } from 'node:fs';
import { inflateSync } from 'node:zlib';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const bakeDir = process.argv[2];
if (!bakeDir) {
  console.error('usage: node three_lightmap.mjs BAKE_DIR');
  process.exit(2);
}

// three from tests/tools/node_modules (npm install there), else a folder on NODE_PATH.
const here = path.dirname(fileURLToPath(import.meta.url));
const roots = [path.join(here, 'node_modules'), ...(process.env.NODE_PATH ?? '').split(':').filter(Boolean)];
const root = roots.find((r) => existsSync(path.join(r, 'three/package.json')));
if (!root) {
  console.error('three is not installed (npm install in tests/tools)');
  process.exit(77);
}
const load = (file) => import(pathToFileURL(path.join(root, 'three', file)).href);
const THREE = await load('build/three.module.js');
const { GLTFLoader } = await load('examples/jsm/loaders/GLTFLoader.js');
const { EXRLoader } = await load('examples/jsm/loaders/EXRLoader.js');

let failures = 0;
const check = (ok, what) => {
  if (!ok) {
    failures += 1;
    console.error(`FAIL: ${what}`);
  }
};

// ---- the recipe (quoted in docs/outputs.md) ----------------------------------------------

// recipe:begin
// Which page each lightmapped mesh uses: the primitive's extension, which GLTFLoader copies
// to mesh.userData.gltfExtensions (the root's stays in parser.json).
function lightmappedMeshes(gltf) {
  const ext = gltf.parser.json.extensions?.RADIOSITY_lightmap;
  if (!ext) return [];
  const found = [];
  gltf.scene.traverse((object) => {
    if (!object.isMesh || !object.geometry.attributes.uv1) return;  // TEXCOORD_1 is "uv1"
    const page = object.userData.gltfExtensions?.RADIOSITY_lightmap?.page;
    found.push({ mesh: object, page, entry: ext.pages[page] });
  });
  return found;
}

// Float pages: EXRLoader gives rows bottom-up, glTF's v runs down from the top row: flipY.
function exrLightmap(parsed) {
  const texture = new THREE.DataTexture(parsed.data, parsed.width, parsed.height, THREE.RGBAFormat, parsed.type);
  texture.flipY = true;
  texture.colorSpace = THREE.LinearSRGBColorSpace;  // lux, linear Rec.709
  texture.minFilter = texture.magFilter = THREE.LinearFilter;
  texture.generateMipmaps = false;
  texture.channel = 1;  // sample with TEXCOORD_1
  texture.needsUpdate = true;
  return texture;
}

// The texel is irradiance E in lux; three's lightMap adds it to the irradiance that its
// Lambertian term turns into albedo × E / π, so lightMapIntensity = 1 is physically right (then
// choose renderer.toneMappingExposure for the scene's light level). A material shared by
// primitives on different pages is cloned per page.
function applyLightmaps(meshes, textures) {
  const clones = new Map();
  for (const { mesh, page } of meshes) {
    const key = `${mesh.material.uuid}/${page}`;
    if (!clones.has(key)) {
      const material = mesh.material.clone();
      material.lightMap = textures[page];
      material.lightMapIntensity = 1.0;
      clones.set(key, material);
    }
    mesh.material = clones.get(key);
  }
}

// RGBM pages (8-bit, for targets without float textures): the glTF texture the page names,
// read without sRGB decoding, decoded in the shader: lux = rgb × a × range.
function useRgbm(material, range) {
  material.lightMapIntensity = range;
  material.onBeforeCompile = (shader) => {
    shader.fragmentShader = shader.fragmentShader.replace('#include <lights_fragment_maps>',
      THREE.ShaderChunk.lights_fragment_maps.replace(
        'vec3 lightMapIrradiance = lightMapTexel.rgb * lightMapIntensity;',
        'vec3 lightMapIrradiance = lightMapTexel.rgb * lightMapTexel.a * lightMapIntensity;'));
  };
}
// The RGBM texture itself: await gltf.parser.getDependency('texture', entry.encoded.texture),
// then texture.colorSpace = THREE.NoColorSpace, texture.channel = 1 (GLTFLoader sets flipY false).
// recipe:end

// ---- an independent PNG reader (8-bit RGBA, non-interlaced, as the bake writes them) --------

function paeth(a, b, c) {
  const p = a + b - c;
  const pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
  return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

function readPngRgba(bytes) {
  let at = 8, width = 0, height = 0;
  const idat = [];
  while (at < bytes.length) {
    const length = bytes.readUInt32BE(at);
    const type = bytes.toString('latin1', at + 4, at + 8);
    const data = bytes.subarray(at + 8, at + 8 + length);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0);
      height = data.readUInt32BE(4);
      if (data[8] !== 8 || data[9] !== 6 || data[12] !== 0) throw new Error('not 8-bit non-interlaced RGBA');
    } else if (type === 'IDAT') idat.push(data);
    at += 12 + length;
  }
  const raw = inflateSync(Buffer.concat(idat));
  const stride = width * 4, out = new Uint8Array(stride * height);
  for (let y = 0; y < height; y += 1) {
    const filter = raw[y * (stride + 1)];
    for (let x = 0; x < stride; x += 1) {
      const v = raw[y * (stride + 1) + 1 + x];
      const a = x >= 4 ? out[y * stride + x - 4] : 0;
      const b = y > 0 ? out[(y - 1) * stride + x] : 0;
      const c = x >= 4 && y > 0 ? out[(y - 1) * stride + x - 4] : 0;
      const predictor = [0, a, b, (a + b) >> 1, paeth(a, b, c)][filter];
      out[y * stride + x] = (v + predictor) & 0xff;
    }
  }
  return { width, height, rgba: out };
}

// ---- the checks ---------------------------------------------------------------------------

const file = path.join(bakeDir, 'scene.glb');
let bytes;
try {
  bytes = await readFile(file);
} catch (error) {
  console.error(`${file}: ${error.message}`);
  process.exit(2);
}
const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const gltf = await new GLTFLoader().parseAsync(buffer, bakeDir + '/');
const ext = gltf.parser.json.extensions?.RADIOSITY_lightmap;
check(ext && ext.quantity === 'irradiance_lux' && ext.texCoord === 1, 'root RADIOSITY_lightmap with quantity and texCoord');
check((gltf.parser.json.extensionsUsed ?? []).includes('RADIOSITY_lightmap'), 'declared in extensionsUsed');

const meshes = lightmappedMeshes(gltf);
check(meshes.length > 0, 'some mesh has TEXCOORD_1');
for (const { mesh, page, entry } of meshes)
  check(Number.isInteger(page) && entry !== undefined, `mesh '${mesh.name}' finds its page (${page})`);

const exr = new EXRLoader().setDataType(THREE.FloatType);
const textures = [];
for (const [index, entry] of (ext?.pages ?? []).entries()) {
  const parsed = exr.parse((await readFile(path.join(bakeDir, entry.hdr))).buffer);
  check(parsed.width === entry.width && parsed.height === entry.height, `page ${index}: EXR size ${parsed.width}x${parsed.height}`);
  textures.push(exrLightmap(parsed));
  const texture = gltf.parser.json.textures[entry.encoded.texture];
  const uri = gltf.parser.json.images[texture.source].uri;
  const png = readPngRgba(await readFile(path.join(bakeDir, decodeURIComponent(uri))));
  check(png.width === entry.width && png.height === entry.height, `page ${index}: PNG size`);
  // PNG row y (top-down) against EXRLoader row height - 1 - y (bottom-up): the flipY above.
  let worst = 0;
  const channels = parsed.data.length / (parsed.width * parsed.height);
  for (let y = 0; y < png.height; y += 1)
    for (let x = 0; x < png.width; x += 1) {
      const p = (y * png.width + x) * 4;
      const e = ((parsed.height - 1 - y) * parsed.width + x) * channels;
      const largest = Math.max(parsed.data[e], parsed.data[e + 1], parsed.data[e + 2]);
      const bound = (0.5 / 255) * (largest + entry.encoded.range / 255) * (1 + 1e-6);
      for (let k = 0; k < 3; k += 1) {
        const lux = (png.rgba[p + k] / 255) * (png.rgba[p + 3] / 255) * entry.encoded.range;
        worst = Math.max(worst, Math.abs(lux - parsed.data[e + k]) / bound);
      }
    }
  check(worst <= 1, `page ${index}: RGBM PNG within the bound of the EXR (worst ${worst.toFixed(3)} of it)`);
}

applyLightmaps(meshes, textures);
for (const { mesh, page } of meshes) {
  check(mesh.material.lightMap === textures[page], `mesh '${mesh.name}' shows page ${page}`);
  check(mesh.material.lightMap.channel === 1, `mesh '${mesh.name}' samples uv1`);
}
const chunk = THREE.ShaderChunk.lights_fragment_maps;
check(chunk.includes('vec3 lightMapIrradiance = lightMapTexel.rgb * lightMapIntensity;'),
  "three's lights_fragment_maps still has the line useRgbm() patches");
if (meshes.length > 0) useRgbm(meshes[0].mesh.material.clone(), ext.pages[0].encoded.range);

// docs/outputs.md quotes the recipe above word for word.
const source = await readFile(fileURLToPath(import.meta.url), 'utf8');
const recipe = source.slice(source.indexOf('// recipe:begin\n') + 16, source.indexOf('// recipe:end'));
const docs = await readFile(path.join(here, '../../docs/outputs.md'), 'utf8');
check(recipe.length > 100 && docs.includes(recipe), 'docs/outputs.md quotes the recipe between recipe:begin and recipe:end');

console.log(`${meshes.length} lightmapped meshes, ${textures.length} pages, three r${THREE.REVISION}: ${failures ? 'FAILED' : 'ok'}`);
process.exit(failures ? 1 : 0);
