// moro three.js viewer. Wrapped by moro.visualization._threejs as
// (function (THREE, uid) { <this file> })(window.__moroThree_r187, "<uid>");
// Reads the scene JSON of the script element moro-UID-data, draws it z-up, wires the controls.
// Every element id carries <uid>, so several viewers can share one page.
"use strict";
const byId = (name) => document.getElementById("moro-" + uid + (name ? "-" + name : ""));
const root = byId("");
try {
  const data = JSON.parse(byId("data").textContent);
  const style = data.style;
  const D = data.dimension;
  const width = data.width, height = data.height, aspect = width / height;

  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(width, height);
  byId("canvas").appendChild(renderer.domElement);

  const scene = new THREE.Scene();
  scene.background = new THREE.Color("#ffffff");
  scene.add(new THREE.AmbientLight(0xffffff, 1.2));
  const sun = new THREE.DirectionalLight(0xffffff, 2.0);
  sun.position.set(D, -2 * D, 3 * D);
  scene.add(sun);

  if (style.show_grid) {
    const grid = new THREE.GridHelper(2 * D, 10, 0x999999, 0xdddddd);
    grid.rotation.x = Math.PI / 2; // GridHelper lies in XZ; the floor of a z-up world is XY
    scene.add(grid);
  }

  const Y = new THREE.Vector3(0, 1, 0);
  const unitCylinder = new THREE.CylinderGeometry(1, 1, 1, 20); // along +y, centred
  const unitCone = new THREE.ConeGeometry(1, 1, 20);
  const flat = (color) => new THREE.MeshBasicMaterial({ color: color });
  const shaded = (color) => new THREE.MeshPhongMaterial({ color: color, shininess: 40 });

  // Place a y-aligned unit shape between points a and b with the given radius.
  function stretch(mesh, a, b, radius) {
    const direction = new THREE.Vector3().subVectors(b, a);
    const length = direction.length();
    mesh.visible = length > 1e-9;
    if (!mesh.visible) return;
    mesh.position.copy(a).addScaledVector(direction, 0.5);
    mesh.quaternion.setFromUnitVectors(Y, direction.divideScalar(length));
    mesh.scale.set(radius, length, radius);
  }

  const scenes = data.scenes;
  const jointCount = scenes[0].joints.length;
  const linkRadius = 0.004 * D * style.link_linewidth;
  const links = [], joints = [], frames = [];
  if (style.show_links) {
    const material = flat(style.link_color);
    for (let k = 1; k < jointCount; k++) {
      const mesh = new THREE.Mesh(unitCylinder, material);
      links.push(mesh);
      scene.add(mesh);
    }
  }
  if (style.show_joints) {
    const geometry = new THREE.SphereGeometry(style.joint_size / 2, 24, 16);
    const material = shaded(style.joint_color);
    for (let k = 1; k < jointCount; k++) {
      const mesh = new THREE.Mesh(geometry, material);
      joints.push(mesh);
      scene.add(mesh);
    }
  }
  let base = null;
  if (style.show_base) {
    const s = style.base_size;
    base = new THREE.Mesh(new THREE.BoxGeometry(s, s, s), shaded(style.base_color));
    base.matrixAutoUpdate = false;
    scene.add(base);
  }
  function triad(scale) {
    const group = new THREE.Group();
    const colors = [0xff0000, 0x00aa00, 0x0000ff];
    const axes = [new THREE.Vector3(1, 0, 0), new THREE.Vector3(0, 1, 0), new THREE.Vector3(0, 0, 1)];
    const origin = new THREE.Vector3();
    for (let a = 0; a < 3; a++) {
      const material = flat(colors[a]);
      const shaft = new THREE.Mesh(unitCylinder, material);
      stretch(shaft, origin, axes[a].clone().multiplyScalar(0.8 * scale), 0.03 * scale);
      const head = new THREE.Mesh(unitCone, material);
      stretch(head, axes[a].clone().multiplyScalar(0.8 * scale), axes[a].clone().multiplyScalar(scale), 0.07 * scale);
      group.add(shaft, head);
    }
    group.matrixAutoUpdate = false;
    return group;
  }
  if (style.show_frames) {
    for (let k = 0; k < scenes[0].frames.length; k++) {
      const group = triad(style.frame_scale);
      frames.push(group);
      scene.add(group);
    }
  }
  let trajectory = null;
  if (style.show_trajectory && data.trajectory.length > 0) {
    const geometry = new THREE.BufferGeometry().setFromPoints(data.trajectory.map((p) => new THREE.Vector3(...p)));
    trajectory = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: style.trajectory_color }));
    scene.add(trajectory);
  }

  const pose = (f) => new THREE.Matrix4().set(
    f.x[0], f.y[0], f.z[0], f.origin[0],
    f.x[1], f.y[1], f.z[1], f.origin[1],
    f.x[2], f.y[2], f.z[2], f.origin[2],
    0, 0, 0, 1);

  // ------------------------------------------------------------------ cameras and views
  const target = new THREE.Vector3(...data.center);
  const halfHeight = data.radius;
  const distance = halfHeight / Math.tan((20 * Math.PI) / 180);
  const orthographic = new THREE.OrthographicCamera(-halfHeight * aspect, halfHeight * aspect, halfHeight, -halfHeight, -100 * distance, 100 * distance);
  const perspective = new THREE.PerspectiveCamera(40, aspect, distance / 100, distance * 100);
  for (const c of [orthographic, perspective]) c.up.set(0, 0, 1);
  let camera = data.camera === "perspective" ? perspective : orthographic;
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.copy(target);

  let pending = false;
  function render() {
    pending = false;
    renderer.render(scene, camera);
  }
  function requestRender() {
    if (!pending) {
      pending = true;
      requestAnimationFrame(render);
    }
  }
  controls.addEventListener("change", requestRender);

  const VIEWS = {
    front: [0, -1, 0],
    top: [0, -1e-4, 1], // a hair off the pole keeps z up on screen
    isometric: [1, -1, 1],
  };
  function setView(name) {
    const direction = new THREE.Vector3(...VIEWS[name]).normalize();
    for (const c of [orthographic, perspective]) {
      c.position.copy(target).addScaledVector(direction, distance);
      c.zoom = 1;
      c.lookAt(target);
      c.updateProjectionMatrix();
    }
    controls.target.copy(target);
    controls.update();
    requestRender();
  }
  function setCamera(kind) {
    const next = kind === "perspective" ? perspective : orthographic;
    if (next === camera) return;
    const offset = new THREE.Vector3().subVectors(camera.position, controls.target);
    // keep the apparent size: orthographic zoom <-> perspective distance
    const scale = camera === orthographic ? 1 / orthographic.zoom : offset.length() / distance;
    next.position.copy(controls.target).addScaledVector(offset.normalize(), distance * (next === perspective ? scale : 1));
    if (next === orthographic) orthographic.zoom = 1 / scale;
    next.updateProjectionMatrix();
    camera = next;
    controls.object = camera;
    controls.update();
    byId("camera").value = kind;
    requestRender();
  }

  // ------------------------------------------------------------------ frames of the animation
  let current = 0;
  function show(index) {
    current = Math.max(0, Math.min(scenes.length - 1, index | 0));
    const s = scenes[current];
    const points = s.joints.map((p) => new THREE.Vector3(...p));
    links.forEach((mesh, k) => stretch(mesh, points[k], points[k + 1], linkRadius));
    joints.forEach((mesh, k) => mesh.position.copy(points[k + 1]));
    frames.forEach((group, k) => group.matrix.copy(pose(s.frames[k])));
    if (base) base.matrix.copy(pose(s.frames[0]));
    if (trajectory && style.trajectory_mode === "trace") trajectory.geometry.setDrawRange(0, current + 1);
    const slider = byId("slider");
    if (slider) {
      slider.value = String(current);
      byId("label").textContent = current + 1 + " / " + scenes.length;
    }
    requestRender();
  }

  byId("front").addEventListener("click", () => setView("front"));
  byId("top").addEventListener("click", () => setView("top"));
  byId("isometric").addEventListener("click", () => setView("isometric"));
  byId("reset").addEventListener("click", () => { setCamera(data.camera); setView("isometric"); });
  byId("camera").addEventListener("change", (event) => setCamera(event.target.value));

  let timer = null;
  const playButton = byId("play");
  function play(on) {
    if (timer !== null) clearInterval(timer);
    timer = on ? setInterval(() => show((current + 1) % scenes.length), data.interval) : null;
    playButton.textContent = on ? "Pause" : "Play";
  }
  if (playButton) {
    playButton.addEventListener("click", () => play(timer === null));
    byId("slider").addEventListener("input", (event) => { play(false); show(Number(event.target.value)); });
  }

  setView("isometric");
  show(0);
  render(); // draw once now, so that the page shows the robot before any animation frame
  if (playButton && data.autoplay && scenes.length > 1) play(true);
  const state = () => ({ frame: current, camera: camera === perspective ? "perspective" : "orthographic", playing: timer !== null });
  window["moroViewer_" + uid] = { show: show, setView: setView, setCamera: setCamera, play: play, state: state, frames: scenes.length };
  root.setAttribute("data-status", "ready");
} catch (error) {
  root.setAttribute("data-status", "error");
  const message = document.createElement("pre");
  message.textContent = "moro viewer: " + error;
  root.appendChild(message);
}
