// The fluoroscopy-style view: a parallel projection along the AP axis with an X-ray look. Attenuation adds up
// along the ray, so the vessels are drawn as faint dark layers that darken where they overlap (much darker
// while contrast is held) and the radio-opaque instrument and magnets black, on a bright, noisy field.
import * as THREE from 'three';
import { SOFTWARE_GL, presetView, tubeGeometry, vec3 } from './view3d.js';

export class Fluoro {
  constructor(canvas) {
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: !SOFTWARE_GL, preserveDrawingBuffer: true });
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xbdbdb4);
    this.camera = new THREE.OrthographicCamera(-1, 1, 1, -1, 1e-4, 10);
    this.vessel = new THREE.MeshBasicMaterial({ color: 0x000000, transparent: true, opacity: 0.035, side: THREE.DoubleSide, depthWrite: false });
    this.opaque = new THREE.MeshBasicMaterial({ color: 0x0c0c0c });
    this.world = new THREE.Group();
    this.scene.add(this.world);
    this.noise = this.makeNoise();
    this.scene.add(this.noise);
    this.contrast = false;
  }

  makeNoise() {
    const n = 128, data = new Uint8Array(n * n * 4);
    for (let i = 0; i < n * n; ++i) { const v = Math.random() * 255; data.set([v, v, v, 255], i * 4); }
    const tex = new THREE.DataTexture(data, n, n);
    tex.wrapS = tex.wrapT = THREE.RepeatWrapping;
    tex.needsUpdate = true;
    this.noiseTexture = tex;
    const m = new THREE.Mesh(new THREE.PlaneGeometry(1, 1),
      new THREE.MeshBasicMaterial({ map: tex, transparent: true, opacity: 0.07, depthTest: false, depthWrite: false }));
    m.renderOrder = 10;
    return m;
  }

  setScene(scene, meshGeom, radius) {
    for (const child of [...this.world.children]) this.world.remove(child);
    this.tube = null;
    this.radius = radius * 1.4;
    this.magnets = [];
    if (meshGeom) this.world.add(new THREE.Mesh(meshGeom, this.vessel));
    for (const m of scene.instrument.magnets) {
      const r = Math.max(m.outer_diameter / 2, this.radius * 1.2);
      const mesh = new THREE.Mesh(new THREE.CylinderGeometry(r, r, Math.max(m.length, 2 * r), 12), this.opaque);
      this.world.add(mesh);
      this.magnets.push(mesh);
    }
    const v = presetView(scene.bounds, 'ap');
    const min = vec3(scene.bounds.min), max = vec3(scene.bounds.max);
    const half = 0.55 * Math.max(max.x - min.x, max.y - min.y, max.z - min.z);
    Object.assign(this.camera, { left: -half, right: half, top: half, bottom: -half, near: half / 1000, far: half * 20 });
    this.camera.up.copy(v.up);
    this.camera.position.copy(v.position);
    this.camera.lookAt(v.target);
    this.camera.updateProjectionMatrix();
    // The noise plane fills the view just in front of the camera.
    this.noise.position.copy(v.position).add(new THREE.Vector3().subVectors(v.target, v.position).normalize().multiplyScalar(half / 100));
    this.noise.quaternion.copy(this.camera.quaternion);
    this.noise.scale.set(2 * half, 2 * half, 1);
  }

  setContrast(on) {
    this.contrast = on;
    this.vessel.opacity = on ? 0.2 : 0.035;
  }

  setState(state) {
    if (this.tube) { this.world.remove(this.tube); this.tube.geometry.dispose(); }
    this.tube = new THREE.Mesh(tubeGeometry(state.nodes, this.radius), this.opaque);
    this.world.add(this.tube);
    const y = new THREE.Vector3(0, 1, 0);
    state.magnets.forEach((m, i) => {
      if (!this.magnets[i]) return;
      this.magnets[i].position.copy(vec3(m.position));
      this.magnets[i].quaternion.setFromUnitVectors(y, vec3(m.direction));
    });
  }

  render() {
    const c = this.renderer.domElement;
    if (c.width !== c.clientWidth || c.height !== c.clientHeight) this.renderer.setSize(c.clientWidth, c.clientHeight, false);
    this.noiseTexture.offset.set(Math.random(), Math.random());
    this.renderer.render(this.scene, this.camera);
  }
}
