// The 3-D view: translucent anatomy, the instrument as a smooth tube through the nodes, magnets, the field as
// arrows on a grid through the workspace, the desired field at p0 as a large arrow, the target.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

export function vec3(a) { return new THREE.Vector3(a[0], a[1], a[2]); }

// A software rasteriser (SwiftShader, llvmpipe: a machine without a GPU, a headless browser) draws without
// multisampling, at one pixel per CSS pixel.
export const SOFTWARE_GL = (() => {
  const gl = document.createElement('canvas').getContext('webgl2') || document.createElement('canvas').getContext('webgl');
  if (!gl) return true;
  const ext = gl.getExtension('WEBGL_debug_renderer_info');
  const name = ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
  gl.getExtension('WEBGL_lose_context')?.loseContext();
  return /swiftshader|llvmpipe|software/i.test(String(name));
})();

// The anatomy mesh from the server's binary: u32 vertex count, u32 triangle count, f32 xyz, u32 ijk.
export function meshGeometry(buffer) {
  const head = new Uint32Array(buffer, 0, 2);
  const positions = new Float32Array(buffer, 8, head[0] * 3);
  const indices = new Uint32Array(buffer, 8 + head[0] * 12, head[1] * 3);
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  g.setIndex(new THREE.BufferAttribute(indices, 1));
  g.computeVertexNormals();
  g.computeBoundingSphere();
  return g;
}

// A smooth tube through the nodes (centripetal Catmull-Rom), as the reference's visual model interpolates.
export function tubeGeometry(nodes, radius) {
  const points = nodes.map(vec3);
  const curve = new THREE.CatmullRomCurve3(points, false, 'centripetal');
  return new THREE.TubeGeometry(curve, Math.max(16, points.length * 4), radius, 10, false);
}

// Camera placement for a preset: AP looks from anterior (+y) with z up; lateral from the patient's left (+x);
// a flat workspace (a planar phantom) is seen from above in AP.
export function presetView(bounds, name) {
  const min = vec3(bounds.min), max = vec3(bounds.max);
  const size = new THREE.Vector3().subVectors(max, min);
  const centre = new THREE.Vector3().addVectors(min, max).multiplyScalar(0.5);
  const flat = size.z < 0.2 * Math.max(size.x, size.y);
  const reach = 1.3 * Math.max(size.x, size.y, size.z);
  if (flat) {
    return name === 'lateral'
      ? { position: centre.clone().add(new THREE.Vector3(0, -reach, 0.6 * reach)), target: centre, up: new THREE.Vector3(0, 0, 1) }
      : { position: centre.clone().add(new THREE.Vector3(0, 0, reach)), target: centre, up: new THREE.Vector3(0, 1, 0) };
  }
  return name === 'lateral'
    ? { position: centre.clone().add(new THREE.Vector3(reach, 0, 0)), target: centre, up: new THREE.Vector3(0, 0, 1) }
    : { position: centre.clone().add(new THREE.Vector3(0, reach, 0)), target: centre, up: new THREE.Vector3(0, 0, 1) };
}

export class View3D {
  constructor(canvas) {
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: !SOFTWARE_GL, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(SOFTWARE_GL ? 1 : Math.min(window.devicePixelRatio, 1.5));
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x1b2028);
    this.camera = new THREE.PerspectiveCamera(40, 1, 1e-4, 10);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.enableDamping = true;
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x334455, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.4);
    sun.position.set(1, 2, 3);
    this.scene.add(sun);
    this.world = new THREE.Group();
    this.scene.add(this.world);
    this.follow = false;
    this.tubeMaterial = new THREE.MeshStandardMaterial({ color: 0x3fa8ff, roughness: 0.35, metalness: 0.1 });
    this.magnetMaterial = new THREE.MeshStandardMaterial({ color: 0xb0b6c0, roughness: 0.25, metalness: 0.9 });
  }

  resize() {
    const c = this.renderer.domElement;
    const w = c.clientWidth, h = c.clientHeight;
    if (c.width !== Math.floor(w * this.renderer.getPixelRatio()) || c.height !== Math.floor(h * this.renderer.getPixelRatio())) {
      this.renderer.setSize(w, h, false);
      this.camera.aspect = w / Math.max(1, h);
      this.camera.updateProjectionMatrix();
    }
  }

  clear() {
    for (const child of [...this.world.children]) {
      this.world.remove(child);
      child.traverse?.(o => { o.geometry?.dispose(); });
    }
    this.tube = null;
    this.magnets = [];
    this.arrows = [];
  }

  setScene(scene, meshGeom) {
    this.clear();
    this.info = scene;
    const size = new THREE.Vector3().subVectors(vec3(scene.bounds.max), vec3(scene.bounds.min));
    this.extent = Math.max(size.x, size.y, size.z);
    this.camera.near = this.extent / 2000;
    this.camera.far = this.extent * 20;
    if (meshGeom) {
      const anatomy = new THREE.Mesh(meshGeom, new THREE.MeshPhongMaterial({
        color: 0xd46a6a, transparent: true, opacity: 0.22, side: THREE.DoubleSide, depthWrite: false, shininess: 40 }));
      anatomy.renderOrder = 2;
      this.world.add(anatomy);
    }
    for (const c of scene.centerlines) {
      const g = new THREE.BufferGeometry().setFromPoints(c.points.map(vec3));
      this.world.add(new THREE.Line(g, new THREE.LineBasicMaterial({ color: 0x6d7785, transparent: true, opacity: 0.5 })));
    }
    if (scene.target) {
      const s = new THREE.Mesh(new THREE.SphereGeometry(this.extent * 0.02, 20, 12),
        new THREE.MeshBasicMaterial({ color: 0x5fd37a, transparent: true, opacity: 0.6 }));
      s.position.copy(vec3(scene.target.point));
      this.world.add(s);
    }
    // Field arrows on the grid, and the desired field at p0.
    const spacing = this.extent / 6;
    this.arrowLength = spacing * 0.6;
    for (const p of scene.field_grid) {
      const a = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), vec3(p), this.arrowLength, 0x9fd0ff, this.arrowLength * 0.3, this.arrowLength * 0.15);
      a.line.material.transparent = true;
      a.line.material.opacity = 0.7;
      this.world.add(a);
      this.arrows.push(a);
    }
    this.bigArrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), vec3(scene.p0), spacing * 2, 0xffd84a, spacing * 0.5, spacing * 0.25);
    this.world.add(this.bigArrow);
    this.radius = Math.max(1.5 * scene.instrument.outer_radius, this.extent / 350);
    for (const m of scene.instrument.magnets) {
      const r = Math.max(m.outer_diameter / 2, this.radius * 1.3);
      const mesh = new THREE.Mesh(new THREE.CylinderGeometry(r, r, Math.max(m.length, 2 * r), 16), this.magnetMaterial);
      this.world.add(mesh);
      this.magnets.push(mesh);
    }
    this.setCamera('ap');
  }

  setCamera(name) {
    if (!this.info) return;
    this.follow = name === 'follow';
    const v = presetView(this.info.bounds, name === 'follow' ? 'ap' : name);
    this.camera.up.copy(v.up);
    this.camera.position.copy(v.position);
    this.controls.target.copy(v.target);
    this.controls.update();
  }

  setState(state, bmax) {
    if (this.tube) {
      this.world.remove(this.tube);
      this.tube.geometry.dispose();
    }
    this.tube = new THREE.Mesh(tubeGeometry(state.nodes, this.radius), this.tubeMaterial);
    this.world.add(this.tube);
    const y = new THREE.Vector3(0, 1, 0);
    state.magnets.forEach((m, i) => {
      const mesh = this.magnets[i];
      if (!mesh) return;
      mesh.position.copy(vec3(m.position));
      mesh.quaternion.setFromUnitVectors(y, vec3(m.direction));
    });
    state.field_grid.forEach((b, i) => {
      const a = this.arrows[i];
      const v = vec3(b);
      const n = v.length();
      a.visible = n > 1e-9;
      if (!a.visible) return;
      a.setDirection(v.clone().divideScalar(n));
      const l = this.arrowLength * Math.min(1, n / bmax);
      a.setLength(Math.max(l, this.arrowLength * 0.2), this.arrowLength * 0.3, this.arrowLength * 0.15);
    });
    const f = vec3(state.field);
    this.bigArrow.visible = f.length() > 1e-9;
    if (this.bigArrow.visible) this.bigArrow.setDirection(f.normalize());
    if (this.follow) {
      const tip = vec3(state.tip.position), d = vec3(state.tip.direction);
      const back = d.clone().multiplyScalar(-this.extent * 0.25);
      const side = new THREE.Vector3().crossVectors(d, this.camera.up).normalize().multiplyScalar(this.extent * 0.12);
      this.camera.position.copy(tip.clone().add(back).add(side));
      this.controls.target.copy(tip);
    }
  }

  render() {
    this.resize();
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
  }
}
