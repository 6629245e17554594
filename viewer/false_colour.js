// The false-colour view of the lightmaps: each texel's luminance (lux) through a colour ramp,
// on a linear or a log scale, and the legend that draws the same ramp with its lux values.
import * as THREE from 'three';

// Google's Turbo ramp, polynomial fit (Mikhailov 2019): a colour for t in [0, 1], sRGB-encoded
// components in [0, 1]. Distinct colours along its length, so a colour reads back to one value.
// The bake's pictures (preview_falsecolour.png, grids/*.png) use the same coefficients, scales
// and ticks (engine/output/false_colour.cpp; unit test FalseColour.MatchesTheViewersRamp).
const RED = [0.13572138, 4.61539260, -42.66032258, 132.13108234, -152.94239396, 59.28637943];
const GREEN = [0.09140261, 2.19418839, 4.84296658, -14.18503333, 4.27729857, 2.82956604];
const BLUE = [0.10667330, 12.64194608, -60.58204836, 110.36276771, -89.90310912, 27.34824973];

function polynomial(c, t) {
  return c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
}

export function ramp(t) {
  const x = Math.min(1, Math.max(0, t));
  return [RED, GREEN, BLUE].map((c) => Math.min(1, Math.max(0, polynomial(c, x))));
}

const glslCoefficients = (c) => c.map((v) => v.toFixed(8)).join(', ');
const RAMP_GLSL = `
float poly(float c0, float c1, float c2, float c3, float c4, float c5, float t) {
  return c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * c5))));
}
vec3 ramp(float t) {
  float x = clamp(t, 0.0, 1.0);
  return clamp(vec3(poly(${glslCoefficients(RED)}, x), poly(${glslCoefficients(GREEN)}, x),
                    poly(${glslCoefficients(BLUE)}, x)), 0.0, 1.0);
}`;

// Where `lux` falls on the scale, 0 to 1 (the GLSL below computes the same).
export function scalePosition(lux, scale) {
  const { min, max, log } = scale;
  const s = log ? Math.log(Math.max(lux, 1e-30) / min) / Math.log(max / min) : (lux - min) / (max - min);
  return Math.min(1, Math.max(0, s));
}

export function luxAt(position, scale) {
  const { min, max, log } = scale;
  return log ? min * Math.pow(max / min, position) : min + position * (max - min);
}

// The uniforms every false-colour material shares; `update(scale)` changes them all at once.
export function falseColourUniforms() {
  return {
    luxMin: { value: 1 }, luxMax: { value: 1000 }, logScale: { value: true },
    update(scale) {
      this.luxMin.value = scale.min;
      this.luxMax.value = scale.max;
      this.logScale.value = scale.log;
    },
  };
}

// A material showing `lightMap`'s lux through the ramp on UV set `channel`. The colour is
// written as it is (no tone mapping, no colour-space conversion): the legend's colours exactly.
// `rgbmRange` > 0: the texture is RGBM-encoded, lux = rgb × a × rgbmRange.
export function falseColourMaterial(lightMap, shared, { rgbmRange = 0, side = THREE.FrontSide } = {}) {
  return new THREE.RawShaderMaterial({
    glslVersion: THREE.GLSL3,
    side,
    uniforms: {
      lightMap: { value: lightMap }, rgbmRange: { value: rgbmRange },
      luxMin: shared.luxMin, luxMax: shared.luxMax, logScale: shared.logScale,
    },
    vertexShader: `
      in vec3 position;
      in vec2 uv1;
      uniform mat4 modelViewMatrix;
      uniform mat4 projectionMatrix;
      out vec2 vUv;
      void main() {
        vUv = uv1;
        gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
      }`,
    fragmentShader: `
      precision highp float;
      uniform sampler2D lightMap;
      uniform float rgbmRange, luxMin, luxMax;
      uniform bool logScale;
      in vec2 vUv;
      out vec4 colour;
      ${RAMP_GLSL}
      void main() {
        vec4 texel = texture(lightMap, vUv);
        vec3 e = rgbmRange > 0.0 ? texel.rgb * texel.a * rgbmRange : texel.rgb;
        float lux = dot(e, vec3(0.2126, 0.7152, 0.0722));
        float s = logScale ? log(max(lux, 1e-30) / luxMin) / log(luxMax / luxMin)
                           : (lux - luxMin) / (luxMax - luxMin);
        colour = vec4(ramp(s), 1.0);
      }`,
  });
}

// A lux scale for the texels of the pages (an array of Float32Arrays): linear from 0 to the 99.5th percentile of the lit
// texels' luminance (a bright spot under a lamp would squeeze the rest); log over three decades
// below it, or down to the 1st percentile when that is higher.
export function luxScales(pages) {
  let count = 0;
  for (const page of pages) for (const y of page) count += y > 0 && Number.isFinite(y);
  const lit = new Float32Array(count);
  let k = 0;
  for (const page of pages) for (const y of page) if (y > 0 && Number.isFinite(y)) lit[k++] = y;
  lit.sort();
  if (lit.length === 0) return { linear: { min: 0, max: 1, log: false }, log: { min: 0.001, max: 1, log: true } };
  const at = (q) => lit[Math.min(lit.length - 1, Math.floor(q * lit.length))];
  const max = at(0.995);
  const low = at(0.01) < max ? Math.max(at(0.01), max / 1000) : max / 1000;
  return { linear: { min: 0, max, log: false }, log: { min: low, max, log: true } };
}

// Tick values for the legend: 1-2-5 steps on a linear scale, powers of ten (and their 2 and 5
// multiples when few) on a log one.
function ticks(scale) {
  const out = [];
  if (scale.log) {
    const decades = Math.log10(scale.max / scale.min);
    const steps = decades < 2.5 ? [1, 2, 5] : [1];
    for (let e = Math.floor(Math.log10(scale.min)); e <= Math.ceil(Math.log10(scale.max)); ++e)
      for (const m of steps) out.push(m * Math.pow(10, e));
  } else {
    const raw = (scale.max - scale.min) / 5;
    const p = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((m) => m * p).find((s) => s >= raw);
    for (let v = Math.ceil(scale.min / step) * step; v <= scale.max; v += step) out.push(v);
  }
  return out.filter((v) => v >= scale.min * (1 - 1e-9) && v <= scale.max * (1 + 1e-9));
}

const formatLux = (v) => (v >= 100 ? v.toFixed(0) : v >= 1 ? String(+v.toPrecision(2)) : v.toPrecision(1));

// Draws the ramp into `canvas` (one column per position, left = scale.min) and the ticks into
// `tickBox`; the canvas's data-* attributes carry the scale, for reading a colour back.
export function drawLegend(canvas, tickBox, scale) {
  const g = canvas.getContext('2d');
  for (let x = 0; x < canvas.width; ++x) {
    const [r, gr, b] = ramp(x / (canvas.width - 1)).map((c) => Math.round(c * 255));
    g.fillStyle = `rgb(${r}, ${gr}, ${b})`;
    g.fillRect(x, 0, 1, canvas.height);
  }
  Object.assign(canvas.dataset, { min: scale.min, max: scale.max, scale: scale.log ? 'log' : 'linear' });
  tickBox.replaceChildren(...ticks(scale).map((v) => {
    const label = document.createElement('span');
    label.style.left = `${(100 * scalePosition(v, scale)).toFixed(2)}%`;
    label.textContent = formatLux(v);
    return label;
  }));
  tickBox.lastChild?.append(' lx');
}
