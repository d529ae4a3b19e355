/**
 * The three.js stage on the main thread (DESIGN.md data flow, last box): it owns the canvas,
 * the renderer, the theatre, up to two puppets and an orbit camera. The app calls drawPose()
 * with the newest frame and render() from requestAnimationFrame; nothing here allocates per frame.
 */
import {
  ACESFilmicToneMapping,
  Box3,
  Color,
  Fog,
  type Intersection,
  type Object3D,
  PCFShadowMap,
  PerspectiveCamera,
  Raycaster,
  Scene,
  Vector2,
  Vector3,
  WebGLRenderer,
} from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { type BuildName, MAX_TOP_OFFSET } from '../physics/layout.ts';
import {
  BESIDE_SPACING,
  CAMERA_LIMITS,
  type CameraState,
  DEFAULT_VIEW,
  clampCamera,
  fitShadow,
  frameDistance,
  orbitToPosition,
  positionToOrbit,
  rectsOverlap,
  type ScreenRect,
  sideInsets,
} from './framing.ts';
import { PressTravel, insetsSurviveResize, panelChange, panelRect, sameRect } from './framingRules.ts';
import { expandByPose } from './pose.ts';
import type { RenderPuppet } from './puppetShape.ts';
import { PuppetView } from './puppetView.ts';
import { KEY_DIRECTION, KEY_DISTANCE, type Theatre, buildTheatre } from './theatre.ts';

export type { CameraState } from './framing.ts';

/** The largest share of the canvas's height setTopInset() keeps the puppet out of. */
export const MAX_TOP_INSET = 0.45;

export interface StageOptions {
  /** Upper bound on devicePixelRatio (default 2): a 3× phone screen would triple the fill cost. */
  readonly maxPixelRatio?: number;
  /** Soft shadows from the key light (default true). */
  readonly shadows?: boolean;
  /** Multisampling (default true). */
  readonly antialias?: boolean;
}

export type StageErrorCode = 'no-webgl' | 'context-failed';

/** Why the stage could not start, with a message meant for the user's eyes. */
export class StageError extends Error {
  override readonly name = 'StageError';
  readonly code: StageErrorCode;
  constructor(code: StageErrorCode, message: string, options?: { cause?: unknown }) {
    super(message, options);
    this.code = code;
  }
}

export type WebGLSupport = { ok: true } | { ok: false; reason: string };

const NO_WEBGL =
  'Your browser could not start WebGL, which draws the 3D puppet. ' +
  'Turn on hardware acceleration in the browser settings, update the graphics driver, or try a current Chrome, Firefox, Edge or Safari.';
const WEBGL1_ONLY =
  'Your browser offers only WebGL 1, and the 3D stage needs WebGL 2. ' +
  'Update the browser or the graphics driver, or turn on hardware acceleration.';

/**
 * Tries WebGL 2, then WebGL 1, on a throwaway canvas. three.js r163+ draws with WebGL 2 only,
 * so WebGL 1 alone is reported as not enough, with its own message. The test context is
 * released at once: browsers allow only a few live contexts per page.
 */
export function webglSupport(): WebGLSupport {
  if (typeof document === 'undefined') return { ok: false, reason: NO_WEBGL };
  const canvas = document.createElement('canvas');
  let gl2: WebGL2RenderingContext | null = null;
  let gl1: WebGLRenderingContext | null = null;
  try {
    gl2 = canvas.getContext('webgl2');
    if (gl2 === null) gl1 = canvas.getContext('webgl');
  } catch {
    return { ok: false, reason: NO_WEBGL };
  }
  const gl = gl2 ?? gl1;
  gl?.getExtension('WEBGL_lose_context')?.loseContext();
  if (gl2 !== null) return { ok: true };
  return { ok: false, reason: gl1 !== null ? WEBGL1_ONLY : NO_WEBGL };
}

export type GhostMode = 'off' | 'beside' | 'ghost';

export interface PickResult {
  /** Body index in the PuppetSpec. */
  readonly body: number;
  /** The point hit, in the puppet's (physics) coordinates. */
  readonly point: [number, number, number];
  /** The same point in the body's local frame (axis +y), where a nudge would push. */
  readonly local: [number, number, number];
  /** Outward surface normal at the hit, world space, unit length. */
  readonly normal: [number, number, number];
}

const GHOST_OPACITY: Readonly<Record<Exclude<GhostMode, 'off'>, number>> = { beside: 0.6, ghost: 0.35 };
/** Above the control: the handle and a little headroom, so framing never cuts the cross. */
const CONTROL_HEADROOM = 0.14;
const FOV = 38;
/**
 * The margin (m) round the puppets' rest extent inside which an open panel counts as covering
 * them (setOccluder). The dance swings hands and feet further (the demo's p95 is 0.3 m beyond
 * the rest extent), but a margin that wide also reframed a 1280 px desktop, whose lesson panel
 * stands clear of both puppets, and made them a fifth smaller for nothing.
 */
const OVERLAP_REACH = 0.12;

export class Stage {
  readonly canvas: HTMLCanvasElement;
  private readonly container: HTMLElement;
  private readonly renderer: WebGLRenderer;
  private readonly scene = new Scene();
  private readonly camera = new PerspectiveCamera(FOV, 1, 0.05, 60);
  private readonly controls: OrbitControls;
  private readonly theatre: Theatre;
  private readonly maxPixelRatio: number;
  private readonly views: [PuppetView | null, PuppetView | null] = [null, null];
  private ghostMode: GhostMode = 'off';
  private frames = 0;
  private lost = false;
  private disposed = false;
  /** Reframe on resize until the user or setCamera has chosen a view. */
  private autoFrame = true;
  /**
   * A share link's view (setLinkedCamera): its angle and target kept, its distance this
   * screen's framing distance ÷ linkZoom, refitted like the automatic framing until the user
   * moves the camera. Null otherwise.
   */
  private linkZoom: number | null = null;
  /** CSS px at the canvas's top that the control bar covers (setTopInset). */
  private topInset = 0;
  /** Where the open panels float on the canvas (setOccluder), or null. */
  private occluder: ScreenRect | null = null;
  /** CSS px at the canvas's left and bottom the puppet is framed clear of, for the panels (frame()). */
  private sideLeft = 0;
  private sideBottom = 0;
  /** The canvas width, height and insets (top, left, bottom) the camera's projection was last set for. */
  private readonly projected = [0, 0, -1, -1, -1];
  private readonly resizeObserver: ResizeObserver | null;
  private readonly raycaster = new Raycaster();
  private readonly hits: Intersection<Object3D>[] = [];
  private readonly ndc = new Vector2();
  private readonly box = new Box3();
  private readonly tmp = new Vector3();

  constructor(container: HTMLElement, options: StageOptions = {}) {
    const support = webglSupport();
    if (!support.ok) throw new StageError('no-webgl', support.reason);
    this.container = container;
    this.maxPixelRatio = options.maxPixelRatio ?? 2;
    const canvas = document.createElement('canvas');
    canvas.style.display = 'block';
    canvas.style.width = '100%';
    canvas.style.height = '100%';
    // The orbit controls and a nudge use pointer drags; keep the browser from scrolling.
    canvas.style.touchAction = 'none';
    canvas.setAttribute('aria-label', 'The marionette stage (drag to orbit, scroll or pinch to zoom)');
    container.appendChild(canvas);
    this.canvas = canvas;
    try {
      this.renderer = new WebGLRenderer({ canvas, antialias: options.antialias ?? true, powerPreference: 'high-performance' });
    } catch (e) {
      canvas.remove();
      throw new StageError('context-failed', `The 3D stage could not start: ${e instanceof Error ? e.message : String(e)} ${NO_WEBGL}`, { cause: e });
    }
    const r = this.renderer;
    r.shadowMap.enabled = options.shadows ?? true;
    r.shadowMap.type = PCFShadowMap;
    r.toneMapping = ACESFilmicToneMapping;
    r.toneMappingExposure = 1.05;
    canvas.addEventListener('webglcontextlost', this.onLost);
    canvas.addEventListener('webglcontextrestored', this.onRestored);

    this.scene.background = new Color(0x08080b);
    this.scene.fog = new Fog(0x08080b, 9, 24);
    this.theatre = buildTheatre();
    this.scene.add(this.theatre.group);

    const c = new OrbitControls(this.camera, canvas);
    c.enableDamping = true;
    c.dampingFactor = 0.12;
    c.minDistance = CAMERA_LIMITS.minDistance;
    c.maxDistance = CAMERA_LIMITS.maxDistance;
    // Polar angle is measured from +y: elevation e ↔ polar π/2 − e. Never below the horizon
    // through the target, and the target stays above the floor (render()), so never under it.
    c.minPolarAngle = Math.PI / 2 - CAMERA_LIMITS.maxElevation;
    c.maxPolarAngle = Math.PI / 2 - CAMERA_LIMITS.minElevation;
    c.cursor.set(0, 1, 0);
    c.maxTargetRadius = CAMERA_LIMITS.maxTargetOffset;
    c.addEventListener('start', this.onGestureStart);
    c.addEventListener('change', this.onControlsChange);
    c.addEventListener('end', this.onGestureEnd);
    // Capture: seen before OrbitControls (which captures the pointer) and the nudge.
    this.canvas.addEventListener('pointerdown', this.onPress, true);
    this.canvas.addEventListener('pointermove', this.onPressMove, true);
    this.canvas.addEventListener('pointerup', this.onRelease, true);
    this.canvas.addEventListener('pointercancel', this.onRelease, true);
    this.controls = c;
    this.setCamera({ azimuth: DEFAULT_VIEW.azimuth, elevation: DEFAULT_VIEW.elevation, distance: 3.4, target: [0, 0.95, 0] });
    this.autoFrame = true;

    this.resizeObserver = typeof ResizeObserver === 'undefined' ? null : new ResizeObserver(this.onResize);
    this.resizeObserver?.observe(container);
    window.addEventListener('resize', this.onResize);
    this.resize();
  }

  private readonly onResize = (): void => this.resize();
  /**
   * A view counts as chosen once a drag (a press that travels TAP_SLOP or more), a wheel or
   * a pinch has moved the camera; a tap on the empty stage leaves the framing automatic
   * (PressTravel). A nudge never reaches the orbit: nudgeAt turns it off for the press.
   */
  private gesture = false;
  private readonly press = new PressTravel();
  private readonly onPress = (e: PointerEvent): void => this.press.down(e.pointerId, e.clientX, e.clientY, e.isPrimary);
  private readonly onPressMove = (e: PointerEvent): void => this.press.move(e.pointerId, e.clientX, e.clientY);
  private readonly onRelease = (e: PointerEvent): void => this.press.up(e.pointerId);
  private readonly onGestureStart = (): void => {
    this.gesture = true;
  };
  private readonly onControlsChange = (): void => {
    if (!this.gesture || !this.press.meant) return;
    this.autoFrame = false;
    this.linkZoom = null;
  };
  private readonly onGestureEnd = (): void => {
    this.gesture = false;
  };
  private readonly onLost = (): void => {
    this.lost = true;
  };
  private readonly onRestored = (): void => {
    this.lost = false;
  };

  /** Frames rendered so far (the browser tests wait on it). */
  get frameCount(): number {
    return this.frames;
  }

  /** The live puppet's build, or null before setPuppet (the app rebuilds when the worker's differs). */
  get puppetBuild(): BuildName | null {
    return this.views[0]?.spec.build ?? null;
  }

  /** The live puppet's body count (0 before setPuppet): frames with another count are skipped. */
  get puppetBodyCount(): number {
    return this.views[0]?.spec.bodies.length ?? 0;
  }

  /** Where the camera is, in world (= physics) coordinates, e.g. to push a nudge away from the viewer. */
  cameraPosition(): [number, number, number] {
    const p = this.camera.position;
    return [p.x, p.y, p.z];
  }

  /** True while the browser has taken the GPU context away (render() does nothing then). */
  get contextLost(): boolean {
    return this.lost;
  }

  /**
   * Builds (or rebuilds, for the build switch) a puppet's meshes. Slot 1 is the lesson view's
   * second puppet: translucent, no shadow, shown by setGhost(). The old meshes' GPU buffers
   * and materials are freed.
   */
  setPuppet(spec: RenderPuppet, slot: 0 | 1 = 0): void {
    this.views[slot]?.dispose();
    const view = new PuppetView(spec, { ghost: slot === 1 });
    this.views[slot] = view;
    this.scene.add(view.group);
    if (slot === 0) {
      this.fitShadow(view);
      this.reframe();
    }
    this.layoutGhost();
  }

  /** Shows the second puppet beside the first, over it as a ghost, or not at all. */
  setGhost(slot: 1, mode: GhostMode): void {
    if (slot !== 1) return;
    this.ghostMode = mode;
    this.layoutGhost();
  }

  private layoutGhost(): void {
    const [live, ghost] = this.views;
    const beside = this.ghostMode === 'beside' && ghost !== null;
    live?.group.position.set(beside ? -BESIDE_SPACING / 2 : 0, 0, 0);
    if (ghost === null) return;
    ghost.group.visible = this.ghostMode !== 'off';
    ghost.group.position.set(beside ? BESIDE_SPACING / 2 : 0, 0, 0);
    if (this.ghostMode !== 'off') ghost.setOpacity(GHOST_OPACITY[this.ghostMode]);
    // Two puppets side by side need a wider picture (a narrow, portrait window most of all).
    this.reframe();
  }

  /**
   * Copies a pose frame into a puppet (no allocation). Returns false when there is no puppet
   * in that slot or the frame is for another build (a stale frame across a rebuild).
   */
  drawPose(pose: Float64Array, slot: 0 | 1 = 0): boolean {
    const view = this.views[slot];
    return view !== null && view.drawPose(pose);
  }

  /** Draws one frame. Called from the app's requestAnimationFrame; never throws on a lost context. */
  render(): void {
    if (this.disposed || this.lost) return;
    const t = this.controls.target;
    if (t.y < CAMERA_LIMITS.minTargetY) t.y = CAMERA_LIMITS.minTargetY;
    else if (t.y > CAMERA_LIMITS.maxTargetY) t.y = CAMERA_LIMITS.maxTargetY;
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
    this.frames++;
  }

  /** Matches the drawing buffer to the container's size and the (capped) pixel ratio. */
  resize(): void {
    if (this.disposed) return;
    const w = this.container.clientWidth;
    const h = this.container.clientHeight;
    if (w <= 0 || h <= 0) return;
    const ratio = Math.min(window.devicePixelRatio || 1, this.maxPixelRatio);
    if (this.renderer.getPixelRatio() !== ratio) this.renderer.setPixelRatio(ratio);
    const size = this.renderer.getSize(new Vector2());
    if (size.x !== w || size.y !== h) this.renderer.setSize(w, h, false);
    if (!insetsSurviveResize(this.fitting, this.projected[0] !== w || this.projected[1] !== h)) this.clearSideInsets();
    if (this.applyProjection(w, h)) this.reframe();
  }

  /** True while the stage frames the puppets itself: its own framing, or a link's view refitted. */
  private get fitting(): boolean {
    return this.autoFrame || this.linkZoom !== null;
  }

  /** Frames again after a change of size, puppet or layout: the app's framing, or a link's view refitted. */
  private reframe(): void {
    if (this.fitting) this.frame();
  }

  private clearSideInsets(): void {
    this.sideLeft = 0;
    this.sideBottom = 0;
  }

  /**
   * How much of the canvas's top the app's control bar covers, in CSS px (the bar floats over
   * the stage). The picture is then framed in the part below it: the camera's frustum is that
   * part's, extended upward over the covered strip, so the theatre still fills the whole
   * canvas while the puppet, its strings and its control are framed where they can be seen.
   * At most MAX_TOP_INSET of the height is given up, so a very short window still shows a
   * puppet of a useful size (its control may then reach under the bar).
   */
  setTopInset(px: number): void {
    if (this.disposed) return;
    const v = Number.isFinite(px) && px > 0 ? Math.round(px) : 0;
    if (v === this.topInset) return;
    this.topInset = v;
    // Panel insets do not depend on the bar (the panels sit at the bottom left): under a chosen
    // view they stay, so folding or unfolding the bar (to reach Share on a phone) keeps the picture.
    const w = this.container.clientWidth;
    const h = this.container.clientHeight;
    if (w > 0 && h > 0 && this.applyProjection(w, h)) this.reframe();
  }

  /**
   * Where the page's panels (lesson, share link, take) float over the canvas, in CSS px from
   * its top-left corner, or null when none is open. Where they would cover the puppet (a
   * phone's small stage), the next framing fits the puppet clear of them (sideInsets); on a
   * wide stage they leave it free and nothing changes. A view the user has chosen is kept.
   */
  setOccluder(rect: ScreenRect | null): void {
    if (this.disposed) return;
    const r = panelRect(rect);
    const o = this.occluder;
    if (sameRect(r, o)) return;
    this.occluder = r;
    const w = this.container.clientWidth;
    const h = this.container.clientHeight;
    if (!(w > 0 && h > 0)) return;
    const change = panelChange(o, r, this.fitting, this.sideLeft !== 0 || this.sideBottom !== 0, (panel) => {
      const box = this.framedBox();
      return box === null || rectsOverlap(panel, this.screenRectOf(box, OVERLAP_REACH, w, h));
    });
    if (change === 'clear-insets') {
      this.clearSideInsets();
      this.applyProjection(w, h);
    } else if (change === 'frame') {
      this.frame();
    }
  }

  /** Sets the camera's aspect and view offset for a w × h canvas; true when they changed. */
  private applyProjection(w: number, h: number): boolean {
    const inset = Math.min(this.topInset, Math.floor(h * MAX_TOP_INSET));
    const left = Math.min(this.sideLeft, w - 1);
    const bottom = Math.min(this.sideBottom, h - inset - 1);
    const p = this.projected;
    if (p[0] === w && p[1] === h && p[2] === inset && p[3] === left && p[4] === bottom) return false;
    p[0] = w;
    p[1] = h;
    p[2] = inset;
    p[3] = left;
    p[4] = bottom;
    const visibleW = w - left;
    const visible = h - inset - bottom;
    this.camera.aspect = visibleW / visible;
    // The frame the framing fits (visibleW × visible) sits below the bar and clear of the
    // panels; the canvas (w × h) extends it up, left and down, so the theatre fills it.
    if (inset > 0 || left > 0 || bottom > 0) this.camera.setViewOffset(visibleW, visible, -left, -inset, w, h);
    else this.camera.clearViewOffset();
    this.camera.updateProjectionMatrix();
    // OrbitControls sizes a pan step from the fov and the canvas height, but the fov now
    // spans only the visible part: scale it back so the stage stays under the pointer.
    this.controls.panSpeed = h / visible;
    return true;
  }

  /**
   * Points the camera at the live puppet so that all of it — strings and control included —
   * fits the picture, from the current azimuth and elevation; in the lesson's 'beside' layout,
   * both puppets (each stands BESIDE_SPACING / 2 from the centre).
   */
  frame(): void {
    const box = this.framedBox();
    if (box === null) return;
    // Framed below the bar first; then, if an open panel covers that picture, clear of it.
    const w = this.container.clientWidth;
    const h = this.container.clientHeight;
    this.clearSideInsets();
    if (w > 0 && h > 0) this.applyProjection(w, h);
    this.aim(box);
    if (this.occluder === null || !(w > 0 && h > 0)) return;
    const top = Math.min(this.topInset, Math.floor(h * MAX_TOP_INSET));
    const side = sideInsets(w, h, top, this.occluder, this.screenRectOf(box, OVERLAP_REACH, w, h));
    if (side.left === 0 && side.bottom === 0) return;
    this.sideLeft = side.left;
    this.sideBottom = side.bottom;
    this.applyProjection(w, h);
    this.aim(box);
  }

  /** What frame() fits: the live puppet's rest extent, and in the 'beside' layout both puppets'. */
  private framedBox(): Box3 | null {
    const view = this.views[0];
    if (view === null) return null;
    const box = this.reachBox(view, 0);
    if (this.ghostMode === 'beside' && this.views[1] !== null) {
      box.min.x -= BESIDE_SPACING / 2;
      box.max.x += BESIDE_SPACING / 2;
    }
    return box;
  }

  /**
   * The canvas rectangle (CSS px) that `box`, grown by `grow` m sideways, covers from the
   * camera as it is now.
   */
  private screenRectOf(box: Box3, grow: number, w: number, h: number): ScreenRect {
    this.camera.updateMatrixWorld();
    let left = Infinity;
    let top = Infinity;
    let right = -Infinity;
    let bottom = -Infinity;
    for (let i = 0; i < 8; i++) {
      const v = this.tmp.set(i & 1 ? box.max.x + grow : box.min.x - grow, i & 2 ? box.max.y : box.min.y, i & 4 ? box.max.z + grow : box.min.z - grow);
      v.project(this.camera);
      // A corner behind the camera (a linked view zoomed right in) projects mirrored: the box
      // then covers the whole picture.
      if (v.z > 1 || v.z < -1) return { left: 0, top: 0, right: w, bottom: h };
      const x = ((v.x + 1) / 2) * w;
      const y = ((1 - v.y) / 2) * h;
      if (x < left) left = x;
      if (x > right) right = x;
      if (y < top) top = y;
      if (y > bottom) bottom = y;
    }
    return { left, top, right, bottom };
  }

  /**
   * Points the camera at `box` from the current azimuth and elevation, so that it fits; for a
   * link's view (linkZoom), keeps its target and stands at that fit's distance ÷ the zoom.
   */
  private aim(box: Box3): void {
    const cur = this.getCamera();
    const zoom = this.linkZoom;
    // A link's view keeps its target, which may be panned off the box's centre: fitted from there.
    const fit = frameDistance(box, cur.azimuth, cur.elevation, FOV, this.camera.aspect, undefined, zoom !== null ? this.controls.target : undefined);
    const keep = this.autoFrame;
    if (zoom !== null) {
      this.setCamera({ azimuth: cur.azimuth, elevation: cur.elevation, distance: fit / zoom, target: cur.target });
      this.linkZoom = zoom;
    } else {
      const target = box.getCenter(this.tmp);
      this.setCamera({ azimuth: cur.azimuth, elevation: cur.elevation, distance: fit, target: [target.x, target.y, target.z] });
    }
    this.autoFrame = keep;
  }

  /**
   * How much closer than its own framing the camera stands now (fit distance ÷ distance, from
   * the current angle, for this canvas): a share link carries it with the view, so a screen of
   * another shape shows the same part of the stage (setLinkedCamera). Null before a puppet.
   */
  framingZoom(): number | null {
    if (this.framedBox() === null) return null;
    // The distance a receiver of this size, bar and panels would fit (frame() for a linked view
    // at zoom 1, panel insets included), measured by doing it and putting everything back.
    const cur = this.getCamera();
    const saved = { auto: this.autoFrame, zoom: this.linkZoom, left: this.sideLeft, bottom: this.sideBottom };
    this.linkZoom = 1;
    this.frame();
    const fit = this.getCamera().distance;
    this.setCamera(cur);
    this.autoFrame = saved.auto;
    this.linkZoom = saved.zoom;
    this.sideLeft = saved.left;
    this.sideBottom = saved.bottom;
    const w = this.container.clientWidth;
    const h = this.container.clientHeight;
    if (w > 0 && h > 0) this.applyProjection(w, h);
    return cur.distance > 0 && Number.isFinite(fit) ? fit / cur.distance : null;
  }

  /**
   * Back to the app's own view, as a fresh page opens (a link without a camera, opened in the
   * same tab after one with a camera): the default angle, then the app's framing. Keeping the
   * angle showed the student the puppet from behind, where a fresh browser showed it from the front.
   */
  resetFraming(): void {
    const cur = this.getCamera();
    this.setCamera({ azimuth: DEFAULT_VIEW.azimuth, elevation: DEFAULT_VIEW.elevation, distance: cur.distance, target: cur.target });
    this.linkZoom = null;
    this.autoFrame = true;
    this.frame();
  }

  /**
   * A share link's view: its angle and target, at this screen's framing distance ÷ `zoom`
   * (framingZoom() on the sender's screen), refitted as the puppets, layout and size change
   * until the user moves the camera. A desktop's distance would crop the puppets on a phone.
   */
  setLinkedCamera(state: CameraState, zoom: number): void {
    this.setCamera(state);
    if (!(zoom > 0) || !Number.isFinite(zoom)) return;
    this.linkZoom = zoom;
    this.frame();
  }

  /** The live puppet's rest extent, the control's handle included, grown by `grow` sideways. */
  private reachBox(view: PuppetView, grow: number): Box3 {
    const box = this.box.makeEmpty();
    expandByPose(view.spec, view.restPose, box);
    box.max.y += CONTROL_HEADROOM;
    box.min.y = Math.max(0, box.min.y - 0.02);
    box.expandByVector(this.tmp.set(grow, 0, grow));
    return box;
  }

  /**
   * Fits the key light's shadow frustum to where the puppet can go: its rest extent grown by the
   * mapping's largest reach (MAX_TOP_OFFSET) and the 'beside' shift. Fitted once per puppet,
   * not per frame, so the soft shadow does not shimmer.
   */
  private fitShadow(view: PuppetView): void {
    const box = this.reachBox(view, MAX_TOP_OFFSET + BESIDE_SPACING / 2);
    box.min.y = 0;
    const fit = fitShadow(box, KEY_DISTANCE);
    const key = this.theatre.key;
    box.getCenter(key.target.position);
    key.position.copy(KEY_DIRECTION).multiplyScalar(fit.lightDistance).add(key.target.position);
    const cam = key.shadow.camera;
    cam.left = -fit.halfSize;
    cam.right = fit.halfSize;
    cam.top = fit.halfSize;
    cam.bottom = -fit.halfSize;
    cam.near = fit.near;
    cam.far = fit.far;
    cam.updateProjectionMatrix();
    key.target.updateMatrixWorld();
    key.shadow.needsUpdate = true;
  }

  /** Which body of the live puppet is under the pointer (client coordinates), for a nudge. */
  pick(clientX: number, clientY: number): PickResult | null {
    const view = this.views[0];
    if (view === null) return null;
    const rect = this.canvas.getBoundingClientRect();
    if (rect.width <= 0 || rect.height <= 0) return null;
    this.ndc.set(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
    this.camera.updateMatrixWorld();
    this.raycaster.setFromCamera(this.ndc, this.camera);
    this.hits.length = 0;
    view.raycast(this.raycaster, this.hits);
    for (const hit of this.hits) {
      const body = view.bodyOf(hit.object);
      if (body < 0) continue;
      const p = view.group.worldToLocal(hit.point.clone());
      const l = view.bodyObjects[body].worldToLocal(hit.point.clone());
      const n = hit.face ? hit.face.normal.clone().transformDirection(hit.object.matrixWorld) : this.tmp.set(0, 1, 0);
      this.hits.length = 0;
      return { body, point: [p.x, p.y, p.z], local: [l.x, l.y, l.z], normal: [n.x, n.y, n.z] };
    }
    this.hits.length = 0;
    return null;
  }

  /**
   * Where a point in the live puppet's coordinates (the pose's frame) appears on the
   * canvas, in CSS pixels from its top-left corner; null when behind the camera. Used by
   * the browser tests to look at the pixels where the puppet hangs.
   */
  project(x: number, y: number, z: number): [number, number] | null {
    const view = this.views[0];
    const rect = this.canvas.getBoundingClientRect();
    const v = this.tmp.set(x, y, z);
    if (view !== null) {
      view.group.updateMatrixWorld();
      v.applyMatrix4(view.group.matrixWorld);
    }
    this.camera.updateMatrixWorld();
    v.project(this.camera);
    if (v.z > 1 || v.z < -1) return null;
    return [((v.x + 1) / 2) * rect.width, ((1 - v.y) / 2) * rect.height];
  }

  /** Places the orbit camera (share links). Values out of range are clamped, never trusted. */
  setCamera(state: CameraState): void {
    this.linkZoom = null;
    const s = clampCamera(state, this.getCamera());
    this.controls.target.set(s.target[0], s.target[1], s.target[2]);
    orbitToPosition(s, this.camera.position);
    this.camera.lookAt(this.controls.target);
    this.controls.update();
    this.autoFrame = false;
  }

  getCamera(): CameraState {
    return positionToOrbit(this.camera.position, this.controls.target);
  }

  /**
   * True once a view has been chosen: the user orbited, zoomed or panned, or setCamera()
   * placed the camera (a share link's view). False while the stage frames the puppet itself.
   */
  get viewChosen(): boolean {
    return !this.autoFrame;
  }

  /** What the GPU holds and what the last frame drew (browser tests check rebuilds free memory). */
  stats(): { geometries: number; textures: number; drawCalls: number; triangles: number; pixelRatio: number } {
    const i = this.renderer.info;
    return {
      geometries: i.memory.geometries,
      textures: i.memory.textures,
      drawCalls: i.render.calls,
      triangles: i.render.triangles,
      pixelRatio: this.renderer.getPixelRatio(),
    };
  }

  /** Turns the mouse/touch orbit on or off (e.g. while the pointer drags a body for a nudge). */
  setOrbitEnabled(enabled: boolean): void {
    this.controls.enabled = enabled;
  }

  dispose(): void {
    if (this.disposed) return;
    this.disposed = true;
    this.resizeObserver?.disconnect();
    window.removeEventListener('resize', this.onResize);
    this.canvas.removeEventListener('webglcontextlost', this.onLost);
    this.canvas.removeEventListener('webglcontextrestored', this.onRestored);
    this.controls.removeEventListener('start', this.onGestureStart);
    this.controls.removeEventListener('change', this.onControlsChange);
    this.controls.removeEventListener('end', this.onGestureEnd);
    this.canvas.removeEventListener('pointerdown', this.onPress, true);
    this.canvas.removeEventListener('pointermove', this.onPressMove, true);
    this.canvas.removeEventListener('pointerup', this.onRelease, true);
    this.canvas.removeEventListener('pointercancel', this.onRelease, true);
    this.controls.dispose();
    this.views[0]?.dispose();
    this.views[1]?.dispose();
    this.views[0] = null;
    this.views[1] = null;
    this.theatre.dispose();
    this.renderer.dispose();
    // Give the context back now: pages may hold only a few, and a rebuilt stage needs one.
    this.renderer.forceContextLoss();
    this.canvas.remove();
  }
}
