// The parts of three.js that Umbra's 3-D view uses, bundled as one classic script that
// defines the global `THREE` (see README.md beside the bundle).
export {
  REVISION, WebGLRenderer, Scene, PerspectiveCamera, Color, Vector3, Group, Object3D,
  BufferGeometry, BufferAttribute, Float32BufferAttribute,
  Line, LineSegments, LineLoop, LineBasicMaterial, LineDashedMaterial, Mesh, MeshBasicMaterial, MeshLambertMaterial,
  Points, PointsMaterial, Sprite, SpriteMaterial, CanvasTexture,
  SphereGeometry, PlaneGeometry, CircleGeometry, RingGeometry, ConeGeometry, CylinderGeometry, BoxGeometry,
  GridHelper, AxesHelper, AmbientLight, DirectionalLight, HemisphereLight, DoubleSide, SRGBColorSpace, MathUtils,
} from 'three';
export { OrbitControls } from 'three/addons/controls/OrbitControls.js';
