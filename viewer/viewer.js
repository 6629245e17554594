// The viewer of one bake (docs/outputs.md): scene.glb lit by its lightmaps alone, seen first as
// preview.png saw it (report.json's "preview": camera and exposure), an exposure slider, a
// false-colour view of the lux, and the bake's preview and convergence plot beside it. A bake
// with light groups gets a slider per group, mixing the groups' lightmaps live (GroupMix).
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
function loadPage(ref, parser) {
  const page = parser.json.extensions?.[EXTENSION]?.pages?.[ref.page];
  return loadPageFile(page, page?.hdr ?? ref.uri, `lightmap page ${ref.page}`, parser);
}

// One entry of the extension's "pages" (or of a group's), its EXR `hdr` or its RGBM texture as
// loadPage says; `luminances: false` leaves the texels' luminances out (null).
async function loadPageFile(page, hdr, what, parser, { luminances = true } = {}) {
  if (page?.encoded && (fragment.get('lightmap') === 'rgbm' || !hdr)) {
    if (page.encoded.encoding !== 'RGBM') throw new Error(`${what}: unknown encoding '${page.encoded.encoding}'`);
    const texture = await parser.getDependency('texture', page.encoded.texture);
    texture.colorSpace = THREE.NoColorSpace;  // RGBM holds linear values: no sRGB decoding
    // Its texels are not read back here: the legend spans up to the encoding's range.
    return { texture, rgbmRange: page.encoded.range, luminances: new Float32Array([page.encoded.range]) };
  }
  if (!hdr) throw new Error(`${what} has no file named in scene.glb`);
  const data = new EXRLoader().parse(await fetchArtifact(hdr));
  const texture = new THREE.DataTexture(data.data, data.width, data.height, THREE.RGBAFormat, data.type);
  // EXRLoader puts the file's last row first (OpenGL's order); glTF's v = 0 is the first row.
  texture.flipY = true;
  texture.colorSpace = THREE.LinearSRGBColorSpace;
  texture.magFilter = texture.minFilter = THREE.LinearFilter;
  texture.needsUpdate = true;
  return { texture, rgbmRange: 0, luminances: luminances ? pageLuminances(data) : null };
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

// ---- light groups ---------------------------------------------------------------------------

// The extension's "groups" (a bake with light groups): each group's pages on the same atlas as
// the root's, which are their sum. Light adds linearly, so a mix of the groups is
// Σ weight_g × page_g texel by texel: per page, that sum is drawn into a half-float texture
// (one additive full-screen pass per group) whenever a weight changes, and the page's lit and
// false-colour materials read that texture as they would the page itself. The root pages still
// give the legend's scale (the all-on lux). An emissive material that a group names as a member
// (report.json's "light_groups") glows at its group's weight too; other emission stays as it is.
class GroupMix {
  constructor(groups, members) {
    this.groups = groups.map((group) => ({ name: group.name, pages: group.pages, weight: { value: 1 } }));
    // Material name → its group's index, for the names in one group's members.
    this.memberOf = new Map();
    for (const [g, group] of this.groups.entries())
      for (const name of members.get(group.name) ?? [])
        this.memberOf.set(name, this.memberOf.has(name) && this.memberOf.get(name) !== g ? null : g);
    this.emitters = [];  // { material, intensity, g }
    this.pages = new Map();  // page index → a promise of { target, scene }
    this.made = [];          // those made, for draw()
    this.camera = new THREE.Camera();  // unused by the passes' shaders; render() wants one
    this.quad = new THREE.PlaneGeometry(2, 2);
    this.dirty = true;
  }

  // The mixed texture of page `index`, made at the first call; its texels are drawn by draw().
  async page(index, parser) {
    if (!this.pages.has(index)) this.pages.set(index, this.makePage(index, parser));
    return this.pages.get(index);
  }

  async makePage(index, parser) {
    const files = await Promise.all(this.groups.map((group) => {
      const page = group.pages?.[index];
      if (!page) throw new Error(`light group '${group.name}' has no lightmap page ${index} in scene.glb`);
      return loadPageFile(page, page.hdr, `light group '${group.name}', lightmap page ${index}`, parser, { luminances: false });
    }));
    const size = (file) => [file.texture.image.width, file.texture.image.height];
    const [width, height] = size(files[0]);
    for (const [g, file] of files.entries())
      if (size(file).join() !== `${width},${height}`)
        throw new Error(`light group '${this.groups[g].name}': lightmap page ${index} is ${size(file).join('×')}, not ${width}×${height}`);
    const target = new THREE.WebGLRenderTarget(width, height, {
      type: THREE.HalfFloatType, format: THREE.RGBAFormat, colorSpace: THREE.NoColorSpace,
      minFilter: THREE.LinearFilter, magFilter: THREE.LinearFilter, generateMipmaps: false, depthBuffer: false,
    });
    const scene = new THREE.Scene();
    files.forEach((file, g) => {
      const quad = new THREE.Mesh(this.quad, mixPassMaterial(file, this.groups[g].weight));
      quad.frustumCulled = false;
      quad.userData.group = g;
      scene.add(quad);
    });
    this.made.push({ target, scene });
    this.dirty = true;
    return { target, scene };
  }

  // `material` (lit, from glTF material `name`) follows its group's weight when it is a member.
  addEmitter(material, name) {
    const g = this.memberOf.get(name);
    if (g === undefined || g === null || material.emissive.equals(new THREE.Color(0))) return;
    this.emitters.push({ material, intensity: material.emissiveIntensity, g });
    material.emissiveIntensity *= this.groups[g].weight.value;
  }

  setWeight(g, weight) {
    this.groups[g].weight.value = weight;
    for (const e of this.emitters) if (e.g === g) e.material.emissiveIntensity = e.intensity * weight;
    this.dirty = true;
  }

  // Draws every page's mix at the current weights (a group at weight 0 is skipped).
  draw(renderer) {
    const previous = renderer.getRenderTarget();
    for (const { target, scene } of this.made) {
      for (const quad of scene.children) quad.visible = this.groups[quad.userData.group].weight.value !== 0;
      renderer.setRenderTarget(target);
      renderer.render(scene, this.camera);  // cleared to 0 first (the renderer's autoClear)
    }
    renderer.setRenderTarget(previous);
    this.dirty = false;
  }
}

// One group's pass: weight × the page's irradiance (decoded from RGBM when it is), added to
// what the target holds. Both are the same size, so each target texel reads one texel centre.
function mixPassMaterial(file, weight) {
  return new THREE.RawShaderMaterial({
    glslVersion: THREE.GLSL3,
    uniforms: { page: { value: file.texture }, rgbmRange: { value: file.rgbmRange }, weight },
    vertexShader: `
      in vec3 position;
      in vec2 uv;
      out vec2 vUv;
      void main() {
        vUv = uv;
        gl_Position = vec4(position.xy, 0.0, 1.0);
      }`,
    fragmentShader: `
      precision highp float;
      uniform sampler2D page;
      uniform float rgbmRange, weight;
      in vec2 vUv;
      out vec4 colour;
      void main() {
        vec4 texel = texture(page, vUv);
        vec3 e = rgbmRange > 0.0 ? texel.rgb * texel.a * rgbmRange : texel.rgb;
        colour = vec4(weight * e, 0.0);
      }`,
    blending: THREE.CustomBlending, blendEquation: THREE.AddEquation,
    blendSrc: THREE.OneFactor, blendDst: THREE.OneFactor,
    depthTest: false, depthWrite: false,
  });
}

// A GroupMix when scene.glb has light groups; null when it has none, or when this browser
// cannot draw into half-float textures (a warning says so, and the all-on pages are shown).
function groupMix(parser, renderer, report) {
  const groups = parser.json.extensions?.[EXTENSION]?.groups;
  if (!Array.isArray(groups) || groups.length === 0) return null;
  const ext = renderer.extensions;
  if (!ext.has('EXT_color_buffer_float') && !ext.has('EXT_color_buffer_half_float')) {
    console.warn('this browser cannot draw into half-float textures: the light groups are shown all on, without sliders');
    return null;
  }
  const members = new Map((report.light_groups ?? []).map((g) => [g.name, g.members ?? []]));
  return new GroupMix(groups, members);
}

// One slider per group (0 to 2, default 1) into #groups; `changed(g, weight)` on each move.
function groupSliders(mix, changed) {
  const rows = mix.groups.map((group, g) => {
    const row = document.createElement('div');
    row.className = 'group';
    const label = document.createElement('label');
    label.htmlFor = `group-${g}`;
    label.textContent = group.name;
    const input = Object.assign(document.createElement('input'),
      { type: 'range', id: `group-${g}`, min: 0, max: 2, step: 0.05, value: 1 });
    input.dataset.group = group.name;
    const output = document.createElement('output');
    output.id = `group-${g}-value`;
    output.htmlFor = input.id;
    const show = () => { output.textContent = `×${Number(input.value).toFixed(2)}`; };
    input.addEventListener('input', () => { show(); changed(g, Number(input.value)); });
    show();
    row.append(label, input, output);
    return { row, input, show };
  });
  $('group-sliders').replaceChildren(...rows.map((r) => r.row));
  $('groups-reset').addEventListener('click', () => {
    rows.forEach((r, g) => { r.input.value = 1; r.show(); mix.setWeight(g, 1); });
    changed(null, 1);
  });
  $('groups').hidden = false;
}

// Gives every mesh its lit and its false-colour material (mesh.userData.{lit, lux}); returns
// the texels' luminances, for the legend's scale. With `mix` (light groups) the materials read
// its mixed pages instead of the all-on ones.
async function applyLightmaps(gltf, uniforms, mix = null) {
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
      mix?.addEmitter(mesh.userData.lit, source.name);
      mesh.userData.lux = new THREE.MeshBasicMaterial({ color: 0x000000, side: source.side });
      continue;
    }
    if (!pages.has(ref.page)) pages.set(ref.page, loadPage(ref, parser));
    const [page, mixed] = await Promise.all([pages.get(ref.page), mix?.page(ref.page, parser)]);
    const shown = mixed ? { texture: mixed.target.texture, rgbmRange: 0 } : page;
    shown.texture.channel = ref.texCoord;
    const key = `${source.uuid}/${ref.page}`;
    if (!materials.has(key)) {
      materials.set(key, {
        lit: litMaterial(source, shown.texture, shown.rgbmRange),
        lux: falseColourMaterial(shown.texture, uniforms, { rgbmRange: shown.rgbmRange, side: source.side }),
      });
      mix?.addEmitter(materials.get(key).lit, source.name);
    }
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
  const renderer = makeRenderer($('view'), view.exposure);
  const mix = groupMix(gltf.parser, renderer, report);
  const uniforms = falseColourUniforms();
  const { meshes, luminances } = await applyLightmaps(gltf, uniforms, mix);
  const scales = luxScales(luminances);
  // The lightmaps hold the lights' effect already: KHR_lights_punctual's lights would count twice.
  const lights = [];
  gltf.scene.traverse((o) => o.isLight && lights.push(o));
  for (const light of lights) light.removeFromParent();
  const scene = new THREE.Scene();
  scene.add(gltf.scene);
  scene.updateMatrixWorld(true);

  const start = previewCamera(view, scene, view.width / view.height);
  const camera = start.camera;
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(start.target);
  controls.update();

  const state = { mode: 'lit', scale: 'log', frames: 0 };
  // The light groups' mix is drawn (when a weight moved) before the frame that shows it.
  const render = () => {
    if (mix?.dirty) mix.draw(renderer);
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

  if (mix) groupSliders(mix, (g, weight) => { if (g !== null) mix.setWeight(g, weight); render(); });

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
  const groups = mix ? `, ${mix.groups.length} light group(s)` : '';
  setStatus(`${meshes.length} meshes, ${report.lightmaps.pages.length} lightmap page(s)${groups}; drag to orbit`);
  document.body.dataset.state = 'ready';
}

function fail(error) {
  console.error(error);
  setStatus(String(error.message ?? error), true);
  document.body.dataset.state = 'failed';
}

main().catch(fail);
