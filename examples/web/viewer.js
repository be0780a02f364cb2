// A glTF written by `shvis export`, in three.js: its baked vertex colours (COLOR_0), or the
// mesh relit from its SH transfer (_SH_T0, _SH_T1, ...) under the map's SH light turned by a
// yaw angle. The light vector is rotated here, in JS (sh_rotation.js), never the transfer:
// each frame the shader takes one dot product per vertex, as shvis' own shaders do.
//
// URL parameters: model (the .glb, default scene.glb), view (baked | relit, default relit),
// yaw (degrees about +Y: the map turned by Ry(yaw), shvis' --rotate-env yaw,0,0) and
// exposure (EV: colours times 2^EV; default: the file's metered_exposure, the workbench's
// meter). Output: linear colours clamped to [0, 1], sRGB-encoded by three.js. Both views use
// unlit materials: what is drawn is the colour itself.
//
// window.shvisViewer.ready resolves, once loaded and drawn, to { info, probe, vertexCount }:
// info is the mesh's shvis extras; probe(view), for tests, draws every vertex as one pixel of
// its own (vertex i at column i % width, row floor(i / width) from the bottom) with that view's
// material and the mesh's own attributes, and returns the 8-bit RGBA of each vertex in order.

import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";
import { rotateSH, yawMatrix } from "./sh_rotation.js";

const FORMAT = 1; // the extras layout this page reads (shvis.export.baked_light.FORMAT_VERSION)
const VIEWS = ["baked", "relit"];

const params = new URLSearchParams(window.location.search);
const state = {
  model: params.get("model") ?? "scene.glb",
  view: params.get("view") ?? "relit",
  yaw: Number(params.get("yaw") ?? 0),
  exposure: params.has("exposure") ? Number(params.get("exposure")) : null,
};
const canvas = document.getElementById("canvas");
const status = document.getElementById("status");
const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
renderer.setSize(canvas.width, canvas.height, false);
const camera = new THREE.PerspectiveCamera(35, canvas.width / canvas.height, 0.01, 1000);
const controls = new OrbitControls(camera, canvas);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0.1, 0.1, 0.12);

/** The relighting material: E = pi (T . L') AO^k per vertex, times albedo and 2^EV. */
function relitMaterial(info) {
  const names = info.attributes.transfer.map((name) => name.toLowerCase());
  const n = (info.lmax + 1) ** 2;
  const terms = [];
  for (let i = 0; i < n; i += 1) {
    terms.push(`${names[Math.floor(i / 4)]}.${"xyzw"[i % 4]} * lightSH[${i}]`);
  }
  const ao = info.attributes.ao.toLowerCase();
  return new THREE.ShaderMaterial({
    uniforms: {
      lightSH: { value: new Float32Array(3 * n) },
      scale: { value: new THREE.Vector3() },
      aoExponent: { value: info.ao_exponent },
    },
    vertexShader: `
      ${names.map((name) => `attribute vec4 ${name};`).join("\n")}
      attribute float ${ao};
      uniform vec3 lightSH[${n}];
      uniform vec3 scale;
      uniform float aoExponent;
      varying vec3 vColor;
      void main() {
        vec3 radiance = ${terms.join(" + ")};
        float occlusion = aoExponent > 0.0 ? pow(max(${ao}, 0.0), aoExponent) : 1.0;
        vColor = scale * max(3.141592653589793 * radiance * occlusion, 0.0);
        gl_PointSize = 1.0;
        gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
      }`,
    fragmentShader: `
      varying vec3 vColor;
      void main() {
        gl_FragColor = vec4(vColor, 1.0);
        #include <colorspace_fragment>
      }`,
  });
}

function checkInfo(info, gl) {
  if (!info || info.format !== FORMAT) {
    throw new Error(`${state.model}: no shvis extras of format ${FORMAT} (write it with shvis export)`);
  }
  const needed = info.attributes.transfer.length + 2; // + position and AO
  const most = gl.getParameter(gl.MAX_VERTEX_ATTRIBS);
  if (needed > most) {
    throw new Error(`lmax ${info.lmax} needs ${needed} vertex attributes, this WebGL has ${most}`);
  }
}

function frame(object) {
  const sphere = new THREE.Box3().setFromObject(object).getBoundingSphere(new THREE.Sphere());
  const distance = sphere.radius / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2));
  camera.position.copy(sphere.center).add(new THREE.Vector3(1, 1, 1).normalize().multiplyScalar(distance));
  camera.near = distance / 100;
  camera.far = distance * 10;
  camera.updateProjectionMatrix();
  controls.target.copy(sphere.center);
  controls.update();
}

async function load() {
  if (!VIEWS.includes(state.view)) throw new Error(`view must be one of ${VIEWS.join(", ")}`);
  const gltf = await new GLTFLoader().loadAsync(state.model);
  let mesh = null;
  gltf.scene.traverse((object) => {
    if (object.isMesh && !mesh) mesh = object;
  });
  const info = mesh?.userData.shvis;
  checkInfo(info, renderer.getContext());
  state.exposure ??= Math.round(info.metered_exposure * 10) / 10;
  const materials = {
    baked: new THREE.MeshBasicMaterial({ vertexColors: true }),
    relit: relitMaterial(info),
  };
  const baked = new THREE.PointsMaterial({ vertexColors: true, size: 1, sizeAttenuation: false });
  scene.add(gltf.scene);
  frame(gltf.scene);

  function update() {
    const exposure = 2 ** state.exposure;
    materials.baked.color.setScalar(exposure);
    baked.color.setScalar(exposure);
    const turned = rotateSH(info.light.sh, yawMatrix(state.yaw));
    materials.relit.uniforms.lightSH.value.set(turned.flat());
    materials.relit.uniforms.scale.value.fromArray(info.albedo).multiplyScalar(exposure);
    mesh.material = materials[state.view];
    renderer.render(scene, camera);
    status.textContent =
      `${state.model}: ${mesh.geometry.attributes.position.count} vertices, lmax ${info.lmax}, ` +
      `${state.view}` + (state.view === "relit" ? ` at yaw ${state.yaw} deg` : "");
  }

  let pixels = null; // the probe's points: the mesh's attributes, one pixel per vertex
  function probe(view) {
    if (!VIEWS.includes(view)) throw new Error(`view must be one of ${VIEWS.join(", ")}`);
    const { width, height } = renderer.domElement;
    const count = mesh.geometry.attributes.position.count;
    const rows = Math.ceil(count / width);
    if (rows > height) throw new Error(`${count} vertices do not fit ${width} x ${height} pixels`);
    if (!pixels) {
      const grid = new Float32Array(3 * count);
      for (let i = 0; i < count; i += 1) {
        grid[3 * i] = (i % width) + 0.5;
        grid[3 * i + 1] = Math.floor(i / width) + 0.5;
      }
      pixels = new THREE.BufferGeometry();
      for (const [name, attribute] of Object.entries(mesh.geometry.attributes)) {
        pixels.setAttribute(name, attribute);
      }
      pixels.setAttribute("position", new THREE.BufferAttribute(grid, 3));
    }
    const probeScene = new THREE.Scene();
    probeScene.add(new THREE.Points(pixels, view === "baked" ? baked : materials.relit));
    const gl = renderer.getContext();
    const out = new Uint8Array(4 * width * rows);
    renderer.render(probeScene, new THREE.OrthographicCamera(0, width, height, 0, -1, 1));
    gl.readPixels(0, 0, width, rows, gl.RGBA, gl.UNSIGNED_BYTE, out);
    update();
    return Array.from(out.subarray(0, 4 * count));
  }

  controls.addEventListener("change", () => renderer.render(scene, camera));
  for (const name of ["view", "yaw", "exposure"]) {
    const input = document.getElementById(name);
    input.value = state[name];
    input.addEventListener("input", () => {
      state[name] = name === "view" ? input.value : Number(input.value);
      update();
    });
  }
  update();
  return { info, probe, vertexCount: mesh.geometry.attributes.position.count };
}

window.shvisViewer = {
  ready: load().catch((error) => {
    status.textContent = `error: ${error.message}`;
    throw error;
  }),
};
