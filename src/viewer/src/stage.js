// What every page that draws a frethand take shares (the viewer, examples/web): the take's
// world with its lights, and the two camera views of the hand.
import * as THREE from 'three';

// A take's scene inside a world with its own lights (one renderer draws both worlds).
export function world(take) {
  const w = new THREE.Scene();
  w.add(new THREE.HemisphereLight(0xffffff, 0x404048, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 2.2);
  sun.position.set(0.4, 1.0, 0.3);
  w.add(sun);
  w.add(take.scene);
  return w;
}

// Two views of a right-handed player's guitar, in the engine frame of docs/skeleton.md (+x from
// string 1 to string N, which is up while the guitar is played; +y out of the board, towards
// the audience; +z from the bridge to the nut, the player's left). The camera looks at the
// hand's centre shifted by `aim`, from `offset` away from that point (metres), `up` its up.
//   player: the guitarist's own look down at the neck, from above the low string, a little
//     towards the body and in front of the board so its face shows; the head bent forward, so
//     up is the audience's way: nut on the left, string 1 at the far edge as in the tab strip.
//   audience: from the front, a little below and towards the body, the low string's side up:
//     the back of the hand under the neck, the fingers coming over the high e, the nut right;
//     aimed below the joints' centre so that the palm under the neck is in the picture.
//   guitar: from the front as far as the guitar from the neck to the bridge needs, aimed at the
//     centre of every hand's joints, so a take with both hands shows the picking hand too.
// ?cam=x,y,z[,ux,uy,uz] overrides the chosen view's offset (and up).
export const CAMERAS = {
  player: {
    offset: new THREE.Vector3(0.24, 0.14, -0.10), aim: new THREE.Vector3(0, 0, 0),
    up: new THREE.Vector3(0.2, 1, 0).normalize(),
  },
  audience: {
    offset: new THREE.Vector3(-0.05, 0.31, -0.08), aim: new THREE.Vector3(-0.025, 0, 0),
    up: new THREE.Vector3(1, 0, 0),
  },
  guitar: {
    offset: new THREE.Vector3(-0.05, 0.8, 0), aim: new THREE.Vector3(0, 0, 0),
    up: new THREE.Vector3(1, 0, 0), allHands: true,
  },
};
