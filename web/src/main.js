// The scanfit viewer: one page, opened from disk, that shows the layers `scanfit view` or
// `scanfit pipeline` put into it. The page carries its settings (JSON, written by
// src/viewer/viewer.cpp) and its scene (a binary glTF, base64, optionally gzip-compressed), so it
// needs no server and no file beside it.

import * as THREE from 'three';
import {OrbitControls} from 'three/addons/controls/OrbitControls.js';
import {GLTFLoader} from 'three/addons/loaders/GLTFLoader.js';

import {fragmentShader, vertexShader} from './shaders.js';

const settings = JSON.parse(document.getElementById('scanfit-settings').textContent);
const viewElement = document.getElementById('view');
const message = document.getElementById('message');

function bytesOfBase64(text) {
  if (Uint8Array.fromBase64) return Uint8Array.fromBase64(text.trim());
  const binary = atob(text.trim());
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; ++i) bytes[i] = binary.charCodeAt(i);
  return bytes;
}

async function sceneBytes() {
  const bytes = bytesOfBase64(document.getElementById('scanfit-scene').textContent);
  if (settings.scene.encoding !== 'gzip') return bytes.buffer;
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('gzip'));
  return new Response(stream).arrayBuffer();
}

function colourOf(rgb) {
  return new THREE.Color(rgb[0] / 255, rgb[1] / 255, rgb[2] / 255);
}

// A table of RGB bytes (base64) as a texture of `width` texels a row, read with texelFetch.
function tableTexture(base64, width) {
  const rgb = bytesOfBase64(base64);
  const count = rgb.length / 3;
  const rows = Math.max(1, Math.ceil(count / width));
  const columns = rows > 1 ? width : count;
  const rgba = new Uint8Array(columns * rows * 4);
  for (let i = 0; i < count; ++i) rgba.set([rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2], 255], 4 * i);
  const texture = new THREE.DataTexture(rgba, columns, rows, THREE.RGBAFormat);
  texture.colorSpace = THREE.NoColorSpace;
  texture.needsUpdate = true;
  return texture;
}

function errorMessage(text) {
  message.textContent = text;
  message.hidden = false;
  console.error(text);
}

// One scalar channel of a packed glTF attribute (`_scalars<k>`: up to four normalized uint16 per
// vertex), without a copy: every channel reads the one buffer the GPU gets.
function channel(geometry, name, index, interleaved) {
  const packed = geometry.getAttribute(name);
  if (!interleaved.has(name)) interleaved.set(name, new THREE.InterleavedBuffer(packed.array, packed.itemSize));
  return new THREE.InterleavedBufferAttribute(interleaved.get(name), 1, index, true);
}

const lighting = settings.lighting;
const lightInView = new THREE.Vector3(...lighting.light).normalize();
const uniforms = {
  u_lighting: {value: new THREE.Vector4(lighting.ambient, lighting.diffuse, lighting.specular, lighting.shininess)},
  u_light: {value: lightInView},
  u_half: {value: lightInView.clone().add(new THREE.Vector3(0, 0, 1)).normalize()},
  u_reflection: {value: false},
  u_along: {value: new THREE.Vector3(1, 0, 0)},
  u_stripes: {value: settings.lights.stripes},
  u_stripe_greys: {value: new THREE.Vector2(settings.colours.stripe_dark / 255, settings.colours.stripe_lit / 255)},
};

function material(layer, geometryInfo) {
  const defines = {};
  const own = {u_base: {value: colourOf(settings.colours.grey)}, u_point_size: {value: 1}};
  if (geometryInfo.kind === 'points') defines.POINTS = 1;
  if (layer.target !== undefined) defines.MOVED = 1;
  if (layer.colour === 'values') {
    defines.VALUES = 1;
    own.u_lut = {value: tableTexture(layer.lut, 4096)};
    own.u_quantized = {value: new THREE.Vector2(...layer.quantized)};
    own.u_domain = {value: new THREE.Vector2(...layer.domain)};
  } else if (layer.colour === 'regions') {
    defines.REGIONS = 1;
    own.u_palette = {value: tableTexture(layer.palette, 256)};
  }
  return new THREE.ShaderMaterial({
    glslVersion: THREE.GLSL3,
    defines,
    uniforms: {...uniforms, ...own},
    vertexShader,
    fragmentShader,
    depthFunc: THREE.LessEqualDepth,
  });
}

function legendElement(layer) {
  const legend = layer.legend;
  const bar = document.createElement('div');
  bar.className = 'colour-bar';
  bar.dataset.layer = layer.name;
  const title = document.createElement('div');
  title.className = 'title';
  title.textContent = `${layer.name}: ${legend.title}`;
  const blocks = document.createElement('div');
  blocks.className = 'blocks';
  const height = 16 * Math.max(legend.blocks.length, 6);
  blocks.style.height = `${height}px`;
  if (legend.blocks.length) {
    for (const rgb of legend.blocks) {
      const block = document.createElement('div');
      block.style.background = `rgb(${rgb.join(',')})`;
      blocks.append(block);
    }
  } else {
    blocks.style.background = `linear-gradient(to top, ${legend.gradient.map((rgb) => `rgb(${rgb.join(',')})`).join(',')})`;
  }
  const labels = document.createElement('div');
  labels.className = 'labels';
  labels.style.height = `${height}px`;
  legend.labels.forEach((text, i) => {
    const label = document.createElement('span');
    // A scale's labels mark the blocks' edges; the regions' name the blocks.
    const at = legend.centred ? (i + 0.5) / legend.labels.length : i / Math.max(1, legend.labels.length - 1);
    label.style.top = `${100 * at}%`;
    label.textContent = text;
    labels.append(label);
  });
  bar.append(title, blocks, labels);
  return bar;
}

async function main() {
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({antialias: true, powerPreference: 'high-performance'});
  } catch (error) {
    errorMessage(`This browser cannot draw WebGL 2 here: ${error.message}`);
    return;
  }
  renderer.setPixelRatio(window.devicePixelRatio);
  renderer.setClearColor(colourOf(settings.colours.background));
  renderer.outputColorSpace = THREE.LinearSRGBColorSpace;  // the colours are sRGB bytes already, as in the PNGs
  viewElement.append(renderer.domElement);

  const bytes = await sceneBytes();
  const gltf = await new Promise((resolve, reject) => new GLTFLoader().parse(bytes, '', resolve, reject));
  gltf.scene.updateMatrixWorld(true);

  const scene = new THREE.Scene();
  const geometries = settings.geometries.map((info) => {
    const object = gltf.scene.getObjectByName(info.node);
    if (!object || !object.geometry) throw new Error(`the scene has no geometry ${info.node}`);
    return {info, geometry: object.geometry, matrix: object.matrixWorld.clone(), interleaved: new Map()};
  });

  const bounds = new THREE.Box3();
  for (const g of geometries) {
    g.geometry.computeBoundingBox();
    bounds.union(g.geometry.boundingBox.clone().applyMatrix4(g.matrix));
  }
  const centre = bounds.getCenter(new THREE.Vector3());
  const radius = Math.max(bounds.getSize(new THREE.Vector3()).length() / 2, 1e-9);

  const layers = settings.layers.map((layer, order) => {
    const g = geometries[layer.geometry];
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', g.geometry.getAttribute('position'));
    geometry.setAttribute('normal', g.geometry.getAttribute('normal'));
    if (layer.target !== undefined) {
      // A shape that moves the geometry's vertices: its morph target's deltas and its own normals.
      geometry.setAttribute('a_offset', g.geometry.morphAttributes.position[layer.target]);
      geometry.setAttribute('normal', g.geometry.getAttribute(`_normals${layer.target}`));
    }
    if (g.geometry.index) geometry.setIndex(g.geometry.index);
    if (layer.colour === 'values')
      geometry.setAttribute('a_value', channel(g.geometry, layer.attribute, layer.channel, g.interleaved));
    if (layer.colour === 'regions')
      geometry.setAttribute('a_region', channel(g.geometry, layer.attribute, layer.channel, g.interleaved));
    const shader = material(layer, g.info);
    const object = g.info.kind === 'points' ? new THREE.Points(geometry, shader) : new THREE.Mesh(geometry, shader);
    object.matrixAutoUpdate = false;
    object.matrix.copy(g.matrix);
    object.frustumCulled = false;
    object.renderOrder = order;  // a later layer covers an earlier one where both are shown
    object.visible = layer.visible;
    scene.add(object);
    return {settings: layer, object, shader, splat: g.info.splat_radius || 0};
  });

  const camera = new THREE.OrthographicCamera(-1, 1, 1, -1, radius * 0.01, radius * 100);
  camera.up.set(0, 0, 1);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);
  controls.enableDamping = false;
  controls.zoomToCursor = true;

  function resize() {
    const width = viewElement.clientWidth, height = viewElement.clientHeight;
    renderer.setSize(width, height, true);
    const aspect = width / Math.max(1, height);
    const half = radius * 1.08;
    camera.left = -half * Math.max(1, aspect);
    camera.right = half * Math.max(1, aspect);
    camera.top = half / Math.min(1, aspect);
    camera.bottom = -half / Math.min(1, aspect);
    camera.updateProjectionMatrix();
  }

  function lookFrom(eye) {
    const direction = new THREE.Vector3(...eye).normalize();
    // Looking straight along z, screen up is +y, as fit_camera() has it.
    camera.up.set(0, 0, 1);
    if (Math.abs(direction.z) > 0.999) camera.up.set(0, 1, 0);
    camera.position.copy(centre).addScaledVector(direction, radius * 10);
    camera.lookAt(centre);
    camera.updateMatrixWorld();
    // Zoomed so the bounding box's outline fills the view but for a margin, as fit_camera() does.
    const extent = new THREE.Vector2();
    const centreInView = centre.clone().applyMatrix4(camera.matrixWorldInverse);
    for (let corner = 0; corner < 8; ++corner) {
      const p = new THREE.Vector3(
          corner & 1 ? bounds.max.x : bounds.min.x, corner & 2 ? bounds.max.y : bounds.min.y,
          corner & 4 ? bounds.max.z : bounds.min.z);
      p.applyMatrix4(camera.matrixWorldInverse).sub(centreInView);
      extent.max(new THREE.Vector2(Math.abs(p.x), Math.abs(p.y)));
    }
    const margin = 0.92;
    camera.zoom = margin *
        Math.min((camera.right - camera.left) / (2 * extent.x || 1), (camera.top - camera.bottom) / (2 * extent.y || 1));
    camera.updateProjectionMatrix();
    controls.update();
  }

  // The lights are fixed to the camera, as a studio's light tunnel is to the designer's eye: they
  // start as the settings' world direction seen from the first view (so that view shows what the
  // reflection picture shows) and the direction slider turns them about the line of sight.
  let along0 = new THREE.Vector3(1, 0, 0);
  const stripes = document.getElementById('stripes');
  const direction = document.getElementById('direction');
  function updateLights() {
    const angle = (Number(direction.value) * Math.PI) / 180;
    uniforms.u_along.value.copy(along0).applyAxisAngle(new THREE.Vector3(0, 0, 1), angle).normalize();
    uniforms.u_stripes.value = Number(stripes.value);
    stripes.nextElementSibling.value = stripes.value;
    direction.nextElementSibling.value = `${direction.value}\u00b0`;
  }

  let pending = false;
  function draw() {
    const pixelsPerUnit = (renderer.domElement.height * camera.zoom) / (camera.top - camera.bottom);
    for (const layer of layers) layer.shader.uniforms.u_point_size.value = Math.max(1, 2 * layer.splat * pixelsPerUnit);
    renderer.render(scene, camera);
  }
  function requestDraw() {
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => {
      pending = false;
      draw();
    });
  }

  // The panel.
  document.getElementById('title').textContent = settings.title;
  const counts = settings.geometries.map(
      (g) => g.kind === 'points' ? `${g.points.toLocaleString('en')} points` :
                                   `${g.triangles.toLocaleString('en')} triangles`);
  document.getElementById('info').textContent = `${settings.layers.length} layers; ${counts.join(', ')}`;
  const legends = document.getElementById('legends');
  function updateLegends() {
    legends.replaceChildren(...layers.filter((l) => l.object.visible && l.settings.legend && !uniforms.u_reflection.value)
                                .map((l) => legendElement(l.settings)));
  }
  const list = document.getElementById('layers');
  for (const layer of layers) {
    const label = document.createElement('label');
    const box = document.createElement('input');
    box.type = 'checkbox';
    box.checked = layer.object.visible;
    box.dataset.layer = layer.settings.name;
    box.addEventListener('change', () => {
      layer.object.visible = box.checked;
      updateLegends();
      requestDraw();
    });
    label.append(box, ` ${layer.settings.name}`);
    label.title = layer.settings.quantity;
    list.append(label);
  }
  for (const radio of document.querySelectorAll('input[name=look]')) {
    radio.addEventListener('change', () => {
      uniforms.u_reflection.value = radio.value === 'reflection' && radio.checked;
      updateLegends();
      requestDraw();
    });
  }
  stripes.value = settings.lights.stripes;
  for (const slider of [stripes, direction]) {
    slider.addEventListener('input', () => {
      updateLights();
      requestDraw();
    });
  }
  for (const button of document.querySelectorAll('.views button')) {
    button.addEventListener('click', () => {
      lookFrom(button.dataset.eye.split(',').map(Number));
      requestDraw();
    });
  }

  controls.addEventListener('change', requestDraw);
  window.addEventListener('resize', () => {
    resize();
    requestDraw();
  });

  resize();
  lookFrom(settings.view.eye);
  along0 = new THREE.Vector3(...settings.lights.direction).transformDirection(camera.matrixWorldInverse);
  updateLights();
  updateLegends();
  message.hidden = true;
  draw();

  // For the browser test and for measuring: the pixels of a fresh frame, and the frame rate of a
  // turning camera.
  window.scanfitViewer = {
    pixels() {
      draw();
      const gl = renderer.getContext();
      const width = gl.drawingBufferWidth, height = gl.drawingBufferHeight;
      const data = new Uint8Array(width * height * 4);
      gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, data);
      let binary = '';
      for (let i = 0; i < data.length; i += 0x8000) binary += String.fromCharCode(...data.subarray(i, i + 0x8000));
      return {width, height, rgba: btoa(binary)};  // rows from the bottom
    },
    frameRate(milliseconds) {
      return new Promise((resolve) => {
        const start = performance.now();
        let frames = 0;
        function step() {
          camera.position.sub(centre).applyAxisAngle(camera.up, 0.02).add(centre);
          camera.lookAt(centre);
          draw();
          renderer.getContext().finish();
          ++frames;
          const elapsed = performance.now() - start;
          if (elapsed < milliseconds)
            requestAnimationFrame(step);
          else
            resolve({frames, seconds: elapsed / 1000, fps: (1000 * frames) / elapsed});
        }
        requestAnimationFrame(step);
      });
    },
    loadMilliseconds: performance.now(),
  };
  document.body.dataset.ready = 'true';
}

main().catch((error) => errorMessage(`The scene could not be shown: ${error.message}`));
