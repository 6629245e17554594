// The viewer of one bake (docs/outputs.md): scene.glb lit by its lightmaps alone, seen first as
// preview.png saw it (report.json's "preview": camera and exposure), an exposure slider, a
// false-colour view of the lux, and the bake's preview and convergence plot beside it.
//
// The page's URL decides where the bake's files are: "artifacts/" beside it, that is
// /artifacts/ under `radiosity view` and /v1/jobs/{id}/artifacts/ on the job endpoint. The
// fragment may carry `token=T` (sent as a bearer token) and `size=preview` (the canvas at the
// preview's pixel size instead of the window's).
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { EXRLoader } from 'three/addons/loaders/EXRLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { drawLegend, falseColourMaterial, falseColourUniforms, luxScales } from './false_colour.js';

const EXTENSION = 'RADIOSITY_lightmap';
const fragment = new URLSearchParams(location.hash.slice(1));
const artifactsBase = new URL('artifacts/', location.href);
const $ = (id) => document.getElementById(id);

// ---- fetching the bake's files --------------------------------------------------------------

let token = fragment.get('token');

// A file of the bake, as an ArrayBuffer. On 401 the token is asked for once and kept.
async function fetchArtifact(name) {
  for (let attempt = 0; ; ++attempt) {
    const headers = token ? { Authorization: `Bearer ${token}` } : {};
    const response = await fetch(new URL(name, artifactsBase), { headers });
    if (response.status === 401 && attempt === 0) {
      token = window.prompt('This server wants a bearer token (radiosity serve --token-file):');
      if (token) continue;
    }
    if (!response.ok) throw new Error(`${name}: ${response.status} ${await errorText(response)}`);
    return response.arrayBuffer();
  }
}

async function errorText(response) {
  const text = await response.text();
  try {
    return JSON.parse(text).error ?? text;
  } catch {
    return text;
  }
}

async function showImage(img, name, type) {
  const blob = new Blob([await fetchArtifact(name)], { type });
  img.src = URL.createObjectURL(blob);
}

// ---- the lightmaps --------------------------------------------------------------------------

// Which page and UV set a mesh's primitive uses: the RADIOSITY_lightmap extension when the
// file has it, else the primitive's extras (which GLTFLoader puts in geometry.userData).
function lightmapRef(mesh, parser) {
  const where = parser.associations.get(mesh);
  const primitive = where && parser.json.meshes?.[where.meshes]?.primitives?.[where.primitives];
  const ext = primitive?.extensions?.[EXTENSION];
  if (ext) return { page: ext.page, texCoord: ext.texCoord ?? 1 };
  const extras = mesh.geometry.userData.lightmap;
  if (extras) return { page: extras.page, texCoord: extras.texCoord ?? 1, uri: extras.uri };
  return null;
}

// Page `ref.page` as { texture, rgbmRange, luminances }: the EXR named by the extension (or by
// the extras), or, with #lightmap=rgbm or without an EXR, the extension's RGBM texture.
async function loadPage(ref, parser) {
  const root = parser.json.extensions?.[EXTENSION];
  const page = root?.pages?.[ref.page];
  const hdr = page?.hdr ?? ref.uri;
  if (page?.encoded && (fragment.get('lightmap') === 'rgbm' || !hdr)) {
    if (page.encoded.encoding !== 'RGBM') throw new Error(`lightmap page ${ref.page}: unknown encoding '${page.encoded.encoding}'`);
    const texture = await parser.getDependency('texture', page.encoded.texture);
    texture.colorSpace = THREE.NoColorSpace;  // RGBM holds linear values: no sRGB decoding
    // Its texels are not read back here: the legend spans up to the encoding's range.
    return { texture, rgbmRange: page.encoded.range, luminances: new Float32Array([page.encoded.range]) };
  }
  if (!hdr) throw new Error(`lightmap page ${ref.page} has no file named in scene.glb`);
  const data = new EXRLoader().parse(await fetchArtifact(hdr));
  const texture = new THREE.DataTexture(data.data, data.width, data.height, THREE.RGBAFormat, data.type);
  // EXRLoader puts the file's last row first (OpenGL's order); glTF's v = 0 is the first row.
  texture.flipY = true;
  texture.colorSpace = THREE.LinearSRGBColorSpace;
  texture.magFilter = texture.minFilter = THREE.LinearFilter;
  texture.needsUpdate = true;
  return { texture, rgbmRange: 0, luminances: pageLuminances(data) };
}

function pageLuminances(data) {
  const texels = data.data;
  const toFloat = data.type === THREE.HalfFloatType ? THREE.DataUtils.fromHalfFloat : (v) => v;
  const out = new Float32Array(texels.length / 4);
  for (let i = 0; i < out.length; ++i)
    out[i] = 0.2126 * toFloat(texels[4 * i]) + 0.7152 * toFloat(texels[4 * i + 1]) + 0.0722 * toFloat(texels[4 * i + 2]);
  return out;
}

// The material a lightmapped mesh is shown with: Lambert, lit by nothing but its lightmap, so
// that outgoing radiance = albedo × E / π (three's BRDF_Lambert) plus the material's emission,
// as the bake's preview computes it. `rgbmRange` > 0: the lightmap is RGBM, decoded in the shader.
function litMaterial(source, lightMap, rgbmRange = 0) {
  const material = new THREE.MeshLambertMaterial({
    name: source.name, color: source.color, map: source.map, vertexColors: source.vertexColors,
    emissive: source.emissive ?? new THREE.Color(0), emissiveMap: source.emissiveMap ?? null,
    emissiveIntensity: source.emissiveIntensity ?? 1, side: source.side, transparent: source.transparent,
    opacity: source.opacity, alphaTest: source.alphaTest, lightMap, lightMapIntensity: 1,
  });
  if (rgbmRange > 0) decodeRgbm(material, rgbmRange);
  return material;
}

const LIGHTMAP_READ = 'vec4 lightMapTexel = texture2D( lightMap, vLightMapUv );';

function decodeRgbm(material, range) {
  const chunk = THREE.ShaderChunk.lights_fragment_maps;
  if (!chunk.includes(LIGHTMAP_READ)) throw new Error('this three.js reads lightmaps differently: the RGBM decoding needs updating');
  material.onBeforeCompile = (shader) => {
    shader.uniforms.rgbmRange = { value: range };
    shader.fragmentShader = 'uniform float rgbmRange;\n' + shader.fragmentShader.replace('#include <lights_fragment_maps>',
      chunk.replace(LIGHTMAP_READ, `${LIGHTMAP_READ}\n lightMapTexel.rgb *= lightMapTexel.a * rgbmRange;`));
  };
  material.customProgramCacheKey = () => 'rgbm';
}

// Gives every mesh its lit and its false-colour material (mesh.userData.{lit, lux}); returns
// the texels' luminances, for the legend's scale.
async function applyLightmaps(gltf, uniforms) {
  const parser = gltf.parser;
  const meshes = [];
  gltf.scene.traverse((o) => o.isMesh && meshes.push(o));
  const pages = new Map();
  const materials = new Map();
  for (const mesh of meshes) {
    const ref = lightmapRef(mesh, parser);
    const source = mesh.material;
    if (!ref) {
      mesh.userData.lit = litMaterial(source, null);
      mesh.userData.lux = new THREE.MeshBasicMaterial({ color: 0x000000, side: source.side });
      continue;
    }
    if (!pages.has(ref.page)) pages.set(ref.page, loadPage(ref, parser));
    const page = await pages.get(ref.page);
    page.texture.channel = ref.texCoord;
    const key = `${source.uuid}/${ref.page}`;
    if (!materials.has(key))
      materials.set(key, {
        lit: litMaterial(source, page.texture, page.rgbmRange),
        lux: falseColourMaterial(page.texture, uniforms, { rgbmRange: page.rgbmRange, side: source.side }),
      });
    Object.assign(mesh.userData, materials.get(key), { lightmapPage: ref.page });
  }
  const luminances = await Promise.all([...pages.values()].map(async (page) => (await page).luminances));
  return { meshes, luminances };
}

// ---- the view -------------------------------------------------------------------------------

function makeRenderer(canvas, exposure) {
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: false });
  // preview.png: pixel = sRGB(clamp(exposure × radiance)) per channel, which is three's linear
  // tone mapping followed by its sRGB output encoding.
  renderer.toneMapping = THREE.LinearToneMapping;
  renderer.toneMappingExposure = exposure;
  renderer.outputColorSpace = THREE.SRGBColorSpace;
  return renderer;
}

// The preview's camera; the orbit target is the first surface straight ahead (or the scene's
// centre when nothing is), so that orbiting turns about what the preview looks at.
function previewCamera(view, scene, aspect) {
  const v = (a) => new THREE.Vector3(...a);
  const camera = new THREE.PerspectiveCamera(THREE.MathUtils.radToDeg(view.camera.yfov), aspect, 0.01, 1e5);
  const position = v(view.camera.position), forward = v(view.camera.forward).normalize();
  camera.position.copy(position);
  camera.up.copy(v(view.camera.up).normalize());
  const hit = new THREE.Raycaster(position, forward).intersectObject(scene, true)[0];
  const box = new THREE.Box3().setFromObject(scene);
  const distance = hit ? hit.distance : Math.max(1e-3, box.getCenter(new THREE.Vector3()).sub(position).dot(forward));
  const target = position.clone().addScaledVector(forward, distance);
  camera.lookAt(target);
  const radius = box.getSize(new THREE.Vector3()).length();
  camera.near = Math.max(1e-4, radius * 1e-4);
  camera.far = radius * 20 + position.distanceTo(box.getCenter(new THREE.Vector3()));
  camera.updateProjectionMatrix();
  return { camera, target };
}

function fitCanvas(renderer, camera, view) {
  const preview = fragment.get('size') === 'preview';
  const stage = $('stage');
  const width = preview ? view.width : stage.clientWidth, height = preview ? view.height : stage.clientHeight;
  renderer.setPixelRatio(preview ? 1 : window.devicePixelRatio);
  renderer.setSize(width, height);
  camera.aspect = width / height;
  camera.updateProjectionMatrix();
}

function setStatus(text, error = false) {
  $('status').textContent = text;
  $('status').classList.toggle('error', error);
}

async function main() {
  const report = JSON.parse(new TextDecoder().decode(await fetchArtifact('report.json')));
  const view = report.preview;
  if (!view?.camera) throw new Error('report.json has no "preview" (a bake from before the viewer): bake again');
  $('title').textContent = report.scene.file.split('/').pop();
  showImage($('preview'), 'preview.png', 'image/png').catch(fail);
  showImage($('convergence'), 'convergence.svg', 'image/svg+xml').catch(fail);

  const loader = new GLTFLoader();
  // Known to this page: without it GLTFLoader warns about the extension on every load.
  loader.register(() => ({ name: EXTENSION }));
  // The images scene.glb names (the extension's RGBM pages) come from the artifacts too.
  if (token) loader.setRequestHeader({ Authorization: `Bearer ${token}` });
  const gltf = await loader.parseAsync(await fetchArtifact('scene.glb'), artifactsBase.href);
  const uniforms = falseColourUniforms();
  const { meshes, luminances } = await applyLightmaps(gltf, uniforms);
  const scales = luxScales(luminances);
  // The lightmaps hold the lights' effect already: KHR_lights_punctual's lights would count twice.
  const lights = [];
  gltf.scene.traverse((o) => o.isLight && lights.push(o));
  for (const light of lights) light.removeFromParent();
  const scene = new THREE.Scene();
  scene.add(gltf.scene);
  scene.updateMatrixWorld(true);

  const renderer = makeRenderer($('view'), view.exposure);
  const start = previewCamera(view, scene, view.width / view.height);
  const camera = start.camera;
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(start.target);
  controls.update();

  const state = { mode: 'lit', scale: 'log', frames: 0 };
  const render = () => {
    for (const mesh of meshes) mesh.material = state.mode === 'lux' ? mesh.userData.lux : mesh.userData.lit;
    renderer.render(scene, camera);
    state.frames += 1;
    document.body.dataset.frames = state.frames;
  };
  const showExposure = () => {
    const stops = Number($('exposure').value);
    renderer.toneMappingExposure = view.exposure * Math.pow(2, stops);
    $('exposure-value').textContent = `${stops > 0 ? '+' : stops < 0 ? '−' : '±'}${Math.abs(stops)} stops (×${renderer.toneMappingExposure.toPrecision(3)})`;
  };
  const showScale = () => {
    const scale = scales[state.scale];
    uniforms.update(scale);
    drawLegend($('legend'), $('legend-ticks'), scale);
  };

  controls.addEventListener('change', render);
  window.addEventListener('resize', () => { fitCanvas(renderer, camera, view); render(); });
  $('exposure').addEventListener('input', () => { showExposure(); render(); });
  for (const input of document.querySelectorAll('input[name=mode]'))
    input.addEventListener('change', () => {
      state.mode = input.value;
      $('legend-box').hidden = state.mode !== 'lux';
      render();
    });
  for (const input of document.querySelectorAll('input[name=scale]'))
    input.addEventListener('change', () => { state.scale = input.value; showScale(); render(); });
  $('reset').addEventListener('click', () => {
    const again = previewCamera(view, scene, camera.aspect);
    camera.position.copy(again.camera.position);
    camera.quaternion.copy(again.camera.quaternion);
    controls.target.copy(again.target);
    controls.update();
    $('exposure').value = 0;
    showExposure();
    render();
  });

  fitCanvas(renderer, camera, view);
  showExposure();
  showScale();
  render();
  // For scripts driving the page (tests/browser): the surface under a canvas pixel, with its
  // lightmap page and TEXCOORD_1.
  window.radiosityViewer = {
    pick(x, y) {
      const size = renderer.getSize(new THREE.Vector2());
      const ndc = new THREE.Vector2((2 * (x + 0.5)) / size.x - 1, 1 - (2 * (y + 0.5)) / size.y);
      const ray = new THREE.Raycaster();
      ray.setFromCamera(ndc, camera);
      const hit = ray.intersectObject(scene, true)[0];
      if (!hit) return null;
      const normal = hit.face.normal.clone().transformDirection(hit.object.matrixWorld);
      return { point: hit.point.toArray(), normal: normal.toArray(), uv1: hit.uv1?.toArray() ?? null,
               page: hit.object.userData.lightmapPage ?? null };
    },
  };
  setStatus(`${meshes.length} meshes, ${report.lightmaps.pages.length} lightmap page(s); drag to orbit`);
  document.body.dataset.state = 'ready';
}

function fail(error) {
  console.error(error);
  setStatus(String(error.message ?? error), true);
  document.body.dataset.state = 'failed';
}

main().catch(fail);
