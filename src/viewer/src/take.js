// One animation ("take") loaded from a glTF written by `frethand play` / `frethand view`
// (docs/skeleton.md): the scene, its mixer, the goal/contact marker nodes, the hands' skinned
// meshes and bones (the fretting hand's, and the picking hand's with its plectrum when the take
// has both), and a bone view (sticks and balls on the joints) to show instead of the skin.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const MARKER = /^(goal|contact)_s(\d+)$/;
const GUITAR = new Set(['fretboard', 'guitar']); // the neck's static children besides the hand

// source: a URL, or {buffer: ArrayBuffer, files: Map(name -> Blob)} picked by the user (a .gltf
// names its .bin by URI; the picked files stand in for them).
export async function loadTake(source, label) {
  const manager = new THREE.LoadingManager();
  const urls = [];
  if (source.files) {
    manager.setURLModifier((url) => {
      const name = decodeURIComponent(url.split('/').pop());
      const blob = source.files.get(name);
      if (!blob) return url;
      const u = URL.createObjectURL(blob);
      urls.push(u);
      return u;
    });
  }
  const loader = new GLTFLoader(manager);
  const gltf = source.buffer
    ? await loader.parseAsync(source.buffer, '')
    : await loader.loadAsync(source);
  urls.forEach((u) => URL.revokeObjectURL(u));
  return new Take(gltf, label);
}

export class Take {
  constructor(gltf, label) {
    this.label = label;
    this.scene = gltf.scene;
    const info = this.scene.userData.frethand;
    if (!info || !(info.fps > 0) || !(info.frames > 0))
      throw new Error(`${label}: not a frethand glTF (no extras.frethand with fps and frames)`);
    this.fps = info.fps;
    this.frames = info.frames;
    this.strings = info.strings;
    this.duration = (this.frames - 1) / this.fps;
    this.clip = gltf.animations[0];
    if (!this.clip) throw new Error(`${label}: the glTF has no animation`);
    this.mixer = new THREE.AnimationMixer(this.scene);
    this.mixer.clipAction(this.clip).play();

    this.markers = { goal: [], contact: [] };
    this.scene.traverse((o) => {
      const m = MARKER.exec(o.name);
      if (m) this.markers[m[1]][Number(m[2]) - 1] = o;
    });
    // Markers are annotations: drawn over the hand (a pressing fingertip covers its own goal),
    // contacts over goals.
    for (const [kind, order] of [['goal', 10], ['contact', 11]])
      for (const node of this.markers[kind])
        node?.traverse((o) => {
          if (!o.isMesh) return;
          o.material = o.material.clone();
          o.material.depthTest = false;
          o.material.transparent = true;
          o.renderOrder = order;
        });
    // Joints: each skin's bones, else every node under the neck's wrist children (no hand mesh).
    // The fretting hand's skin comes first (skins[0]); the camera follows it.
    this.skins = [];
    this.scene.traverse((o) => {
      if (o.isSkinnedMesh) this.skins.push(o);
    });
    const neck = this.scene.getObjectByName('neck');
    const wrists = neck?.children.filter((c) => !GUITAR.has(c.name) && !MARKER.test(c.name)) ?? [];
    this.skin = this.skins[0] ?? null;
    this.hands = this.skins.length
      ? this.skins.map((skin) => skin.skeleton.bones)
      : wrists.map((w) => {
          const bones = [];
          w.traverse((o) => o.name !== info.plectrum && bones.push(o));
          return bones;
        });
    this.bones = this.hands[0] ?? [];
    this.plectrum = info.plectrum ? this.scene.getObjectByName(info.plectrum) : null;
    this.forearm = info.forearm ? this.scene.getObjectByName(info.forearm) : null;
    this.forearmLimb = this.makeForearmLimb(info.forearm_radius);
    this.boneView = this.makeBoneView();
    this.fretboard = this.scene.getObjectByName('fretboard');
    this.addInlays();
  }

  // A stick from every joint to each child joint and a ball on every joint, parented to the
  // joints so the animation carries them; drawn through the neck (the thumb behind it shows).
  makeBoneView() {
    const joints = new Set(this.hands.flat());
    const material = new THREE.MeshBasicMaterial({ color: 0xffc640, depthTest: false, transparent: true });
    const ball = new THREE.SphereGeometry(0.0025, 12, 8);
    const parts = [];
    for (const joint of joints) {
      const b = new THREE.Mesh(ball, material);
      parts.push(b);
      joint.add(b);
      for (const child of [...joint.children]) {
        if (!joints.has(child) || child.position.length() < 1e-6) continue;
        const length = child.position.length();
        const stick = new THREE.Mesh(new THREE.CylinderGeometry(0.0013, 0.0013, length, 8), material);
        stick.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), child.position.clone().normalize());
        stick.position.copy(child.position).multiplyScalar(0.5);
        parts.push(stick);
        joint.add(stick);
      }
    }
    for (const p of parts) p.renderOrder = 5, p.visible = false;
    return parts;
  }

  // The picking hand's forearm (it has no skin): a rounded limb from the elbow to the wrist, of
  // the radius the exporter placed it for (it lies on the body's edge), parented to the forearm
  // node so the animation carries it.
  makeForearmLimb(radius) {
    const wrist = this.forearm?.children.find((c) => c.position.length() > 1e-6);
    if (!wrist) return null;
    const length = wrist.position.length();
    const shape = new THREE.CapsuleGeometry(radius, length, 6, 16).rotateZ(-Math.PI / 2);
    const limb = new THREE.Mesh(shape, new THREE.MeshStandardMaterial({ color: 0xd9a07a, roughness: 0.7 }));
    limb.name = 'forearm_limb';
    limb.quaternion.setFromUnitVectors(new THREE.Vector3(1, 0, 0), wrist.position.clone().normalize());
    limb.position.copy(wrist.position).multiplyScalar(0.5);
    this.forearm.add(limb);
    return limb;
  }

  // Bones on: the sticks show and the skin turns translucent round them; off: the skin alone.
  showBones(on) {
    for (const p of this.boneView) p.visible = on;
    // The two hands share one skin material.
    for (const m of new Set(this.skins.map((s) => s.material))) {
      m.transparent = on;
      m.opacity = on ? 0.3 : 1;
      m.depthWrite = !on;
      m.needsUpdate = true;
    }
  }

  // The picking hand's skin and plectrum shown or hidden (the fretting hand stays).
  showPickingHand(on) {
    if (this.skins[1]) this.skins[1].visible = on;
    if (this.plectrum) this.plectrum.visible = on;
    if (this.forearmLimb) this.forearmLimb.visible = on;
  }

  // Position dots on the board (3, 5, 7, 9, 12, ... as on most guitars) to read positions by,
  // midway between the fret wires, on the board surface (y = 0) under the neck's centre line.
  addInlays() {
    const wires = this.fretWireDistances();
    const disc = new THREE.CircleGeometry(0.0028, 20).rotateX(-Math.PI / 2);
    const material = new THREE.MeshBasicMaterial({ color: 0xe9e2cc });
    for (const fret of [3, 5, 7, 9, 12, 15, 17, 19, 21, 24]) {
      if (fret >= wires.length) continue;
      const z = -(wires[fret - 1] + wires[fret]) / 2;
      for (const x of fret % 12 ? [0] : [-0.009, 0.009]) {
        const dot = new THREE.Mesh(disc, material);
        dot.position.set(x, 0.0002, z);
        this.scene.add(dot);
      }
    }
  }

  // Seconds -> frame index, the same rule as the exporter's STEP marker keys (frame k holds for
  // k/fps <= t < (k+1)/fps).
  frameAt(t) {
    return Math.min(this.frames - 1, Math.max(0, Math.floor(t * this.fps + 1e-6)));
  }

  setTime(t) {
    if (this.live) return; // the stream sets the bones
    this.mixer.setTime(Math.min(Math.max(t, 0), this.duration));
  }

  // Live (`frethand live --view`): the bones follow streamed frames instead of the clip; `names`
  // are the joints' node names in the frames' order: the fretting hand's, then the picking
  // hand's (its wrist first) when it plays.
  goLive(names) {
    this.mixer.stopAllAction();
    this.live = true;
    this.joints = names.map((name) => {
      const node = this.scene.getObjectByName(name);
      if (!node) throw new Error(`${this.label}: no joint ${name} in the glTF`);
      return node;
    });
    // The picking hand's wrist: the other streamed joint that hangs from the neck.
    this.rightWrist = this.joints.find((node, j) => j > 0 && node.parent?.name === 'neck') ?? null;
  }

  // A streamed frame: the wrists' translations and every joint's local rotation (x, y, z, w).
  applyFrame(frame) {
    this.joints[0].position.fromArray(frame.wrist);
    if (this.rightWrist && frame.right_wrist) this.rightWrist.position.fromArray(frame.right_wrist);
    this.joints.forEach((node, j) => node.quaternion.fromArray(frame.rotation, 4 * j));
  }

  // A joint's position in the neck's frame (the exporters' engine frame: docs/skeleton.md).
  jointInNeck(name) {
    const neck = this.scene.getObjectByName('neck');
    this.scene.updateMatrixWorld(true);
    const p = this.scene.getObjectByName(name).getWorldPosition(new THREE.Vector3());
    return neck.worldToLocal(p).toArray();
  }

  // Centre of the fretting hand's joints (or every hand's) in world space (for the camera).
  handCentre(out = new THREE.Vector3(), allHands = false) {
    const bones = allHands ? this.hands.flat() : this.bones;
    out.set(0, 0, 0);
    const p = new THREE.Vector3();
    for (const b of bones) out.add(b.getWorldPosition(p));
    return bones.length ? out.multiplyScalar(1 / bones.length) : out;
  }

  // A tab from the goal markers alone, for a glTF opened without its tab: every run of frames
  // in which string s's goal marker is shown is one fretted note (open strings have no goal).
  // The fret is counted from the fretboard mesh's wires: fret n lies between wires n-1 and n.
  tabFromMarkers() {
    const wires = this.fretWireDistances();
    const notes = [];
    for (let s = 0; s < this.markers.goal.length; ++s) {
      const node = this.markers.goal[s];
      if (!node) continue;
      const scale = this.track(node, 'scale');
      const position = this.track(node, 'position');
      if (!scale || !position) continue;
      let start = -1;
      for (let k = 0; k <= scale.times.length; ++k) {
        const on = k < scale.times.length && scale.values[3 * k] > 0.5;
        const z = k < scale.times.length ? Math.abs(position.values[3 * k + 2]) : 0;
        const changed = start >= 0 && Math.abs(z - Math.abs(position.values[3 * start + 2])) > 1e-6;
        if (start >= 0 && (!on || changed)) {
          const zs = Math.abs(position.values[3 * start + 2]);
          notes.push({
            string: s + 1,
            fret: wires.filter((w) => w < zs).length,
            onset: scale.times[start],
            duration: scale.times[k - 1] - scale.times[start] + 1 / this.fps,
          });
          start = -1;
        }
        if (on && start < 0) start = k;
      }
    }
    notes.sort((a, b) => a.onset - b.onset || a.string - b.string);
    return { notes, from_markers: true };
  }

  track(node, property) {
    return this.clip.tracks.find((t) => t.name === `${node.name}.${property}`);
  }

  // Distances of the fret wires from the nut (|z|): the fretboard's line segments across the
  // neck (both ends at one z).
  fretWireDistances() {
    const z = [];
    this.fretboard?.traverse((o) => {
      if (!o.isLineSegments) return;
      const p = o.geometry.getAttribute('position');
      for (let i = 0; i + 1 < p.count; i += 2)
        if (Math.abs(p.getZ(i) - p.getZ(i + 1)) < 1e-6) z.push(Math.abs(p.getZ(i)));
    });
    return z.sort((a, b) => a - b);
  }
}
