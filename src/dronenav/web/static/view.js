// The map view: world metres (x right, y up) on a canvas, with a grid and axes.
//
// The map, its inflation and the planner's search are each drawn ONCE into an offscreen canvas
// of one pixel per cell and blitted with the world transform every frame, so a frame costs the
// same for a 1000 x 1000 map as for a 20 x 20 one. A frame is only drawn when something changed.

import { b64ToBytes } from "./ros.js";

const OBSTACLE = [30, 80, 200];
const UNKNOWN = [180, 180, 180];
const FRONTIER = [40, 170, 255];
const MAP_FRONTIER = [150, 40, 220];
const TRAIL_POINTS = 200;
/** Replaced paths of the same goal drawn faded, the newest first. */
const REPLACED_PATHS = 3;
const BEAM = "rgba(235,150,0,0.85)";
const BEAM_END = "#b34700";
const BEAM_MISS = "rgba(110,110,110,0.55)";

/** OccupancyGrid.data in rosbridge form (a list, or base64 text) -> Int8Array. */
export function gridData(data) {
  if (typeof data === "string") return new Int8Array(b64ToBytes(data).buffer);
  return Int8Array.from(data);
}

/** The grid's geometry from nav_msgs/MapMetaData; `yaw` (radians) turns the map about its origin. */
export function gridInfo(info) {
  const q = info.origin.orientation || { x: 0, y: 0, z: 0, w: 1 };
  return {
    width: info.width,
    height: info.height,
    resolution: info.resolution,
    ox: info.origin.position.x,
    oy: info.origin.position.y,
    yaw: Math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z)),
  };
}

/** World metres -> map cell coordinates (continuous: the cell (i, j) spans [i, i + 1)). */
export function worldToGrid(info, x, y) {
  const dx = x - info.ox;
  const dy = y - info.oy;
  const c = Math.cos(info.yaw || 0);
  const s = Math.sin(info.yaw || 0);
  return { gx: (c * dx + s * dy) / info.resolution, gy: (-s * dx + c * dy) / info.resolution };
}

/** The world-axis-aligned box around the (possibly turned) map, metres. */
export function gridBounds(info) {
  const c = Math.cos(info.yaw || 0);
  const s = Math.sin(info.yaw || 0);
  const ww = info.width * info.resolution;
  const wh = info.height * info.resolution;
  const xs = [0, c * ww, -s * wh, c * ww - s * wh].map((v) => info.ox + v);
  const ys = [0, s * ww, c * wh, s * ww + c * wh].map((v) => info.oy + v);
  return { x0: Math.min(...xs), x1: Math.max(...xs), y0: Math.min(...ys), y1: Math.max(...ys) };
}

function niceStep(minWorld) {
  const p = Math.pow(10, Math.floor(Math.log10(minWorld)));
  for (const m of [1, 2, 5, 10]) if (m * p >= minWorld) return m * p;
  return 10 * p;
}

/** Size a canvas's pixel buffer to its CSS size times the device pixel ratio (`force`: even
 * when it has that size already, which clears it); true when it was sized. */
export function fitCanvas(canvas, force = false) {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(canvas.clientWidth * dpr));
  const h = Math.max(1, Math.round(canvas.clientHeight * dpr));
  if (!force && canvas.width === w && canvas.height === h) return false;
  canvas.width = w;
  canvas.height = h;
  return true;
}

/** Fill a canvas with the background colour and set its context to draw in CSS pixels;
 * returns [device pixel ratio, width, height], the sizes in CSS pixels. */
export function clearCanvas(canvas, ctx) {
  const dpr = window.devicePixelRatio || 1;
  const cw = canvas.clientWidth;
  const ch = canvas.clientHeight;
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.fillStyle = "#e8eaed";
  ctx.fillRect(0, 0, cw, ch);
  return [dpr, cw, ch];
}

export class MapView {
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.map = null; // {width, height, resolution, ox, oy, data}
    this.layers = { map: null, inflated: null, search: null, frontiers: null };
    this.inflatedInfo = null; // the geometry of the inflation layer
    this.showSearch = true;
    this.showInflated = true;
    this.showBeams = true;
    this.showFrontiers = true;
    this.path = [];
    // Paths the planner replaced while flying to the same goal (replanned on a map that
    // changed), newest first, and how many were replaced; a Bug navigator's /uav/path is the
    // track it flew, which grows and replaces nothing (keepReplaced false).
    this.replaced = [];
    this.replans = 0;
    this.keepReplaced = true;
    this.pathIsForGoal = false;
    this.scan = null; // the latest sensor_msgs/LaserScan: {angles, ranges, rangeMin, rangeMax}
    this.frontiers = null; // frontier cell centres [{x, y}] from /slam_mapping/frontiers
    this.bug = { hits: [], leaves: [] }; // a Bug navigator's hit and leave points, metres
    this.waypoint = null;
    this.goal = null;
    this.drone = null; // {x, y, z, yaw}
    this.trail = [];
    this.cage = null; // {x0, x1, y0, y1}, metres
    this.cageOn = true;
    this.search = null; // progressive reveal state
    this.cam = { cx: 0, cy: 0, scale: 20 };
    this.userMoved = false;
    this.dirty = true;
    this.frameTimes = [];
    this.frameIntervals = [];
    this.lastFrame = null;
    this.onClickWorld = null;
    this.onCursor = null;
    this._resize();
    new ResizeObserver(() => this._resize()).observe(canvas);
    this._bindMouse();
    const loop = (t) => {
      requestAnimationFrame(loop); // first, so that a failing frame cannot stop the drawing
      if (this.dirty) this._frame(t);
    };
    requestAnimationFrame(loop);
  }

  // --- data in ---------------------------------------------------------------------------

  setMap(msg) {
    const info = gridInfo(msg.info);
    const data = gridData(msg.data);
    if (data.length !== info.width * info.height) {
      console.warn(`/map: ${data.length} cells for ${info.width} x ${info.height}`);
      return;
    }
    const stamp = msg.info.map_load_time || {};
    const loadTime = `${stamp.secs}:${stamp.nsecs}`;
    const sameShape =
      this.map && this.map.width === info.width && this.map.height === info.height &&
      this.map.resolution === info.resolution && this.map.ox === info.ox && this.map.oy === info.oy &&
      this.map.yaw === info.yaw;
    // another map (or the same file loaded again): what was drawn over the old one goes
    const newMap = !this.map || !sameShape || this.map.loadTime !== loadTime;
    this.map = { ...info, data, loadTime };
    this.layers.map = this._paintGrid(info, data, (v, px, i) => {
      if (v === 100 || v > 0) {
        // probabilities 1..99 (scale-mode maps, a map built in flight) blend towards the
        // obstacle colour in proportion, as RViz's map scheme greys them: a cell the sensor
        // saw free (a few percent) stays nearly white
        const a = v >= 100 ? 255 : Math.round(255 * (v / 100));
        px[i] = OBSTACLE[0]; px[i + 1] = OBSTACLE[1]; px[i + 2] = OBSTACLE[2]; px[i + 3] = a;
      } else if (v < 0) {
        px[i] = UNKNOWN[0]; px[i + 1] = UNKNOWN[1]; px[i + 2] = UNKNOWN[2]; px[i + 3] = 255;
      } else {
        px[i] = 255; px[i + 1] = 255; px[i + 2] = 255; px[i + 3] = 255;
      }
    });
    // the planner republishes its inflation for every map, maybe before this map arrives:
    // an inflation layer of the right size is kept
    const inf = this.inflatedInfo;
    if (inf && (inf.width !== info.width || inf.height !== info.height)) {
      this.layers.inflated = null;
      this.inflatedInfo = null;
    }
    if (newMap) {
      this.layers.search = null;
      this.layers.frontiers = null;
      this.frontiers = null;
      this.search = null;
      this.path = [];
      this.replaced = [];
      this.replans = 0;
      this.pathIsForGoal = false;
      this.trail = [];
      this.waypoint = null;
      this.goal = null;
    }
    if (!sameShape && !this.userMoved) this.fit();
    this.dirty = true;
  }

  setInflated(msg) {
    const info = gridInfo(msg.info);
    const data = gridData(msg.data);
    if (data.length !== info.width * info.height) return;
    this.inflatedInfo = info;
    this.layers.inflated = this._paintGrid(info, data, (v, px, i) => {
      if (v > 0 && v < 100) {
        // darker nearer the obstacle: the planner writes higher values nearer it
        px[i] = 70; px[i + 1] = 90; px[i + 2] = 150;
        px[i + 3] = Math.round(35 + 120 * (v / 99));
      } else {
        px[i + 3] = 0;
      }
    });
    this.dirty = true;
  }

  /** std_msgs/Int32MultiArray: n expanded cell indices then m frontier indices. */
  setSearch(msg) {
    const info = this.map;
    if (!info) return;
    const dims = (msg.layout && msg.layout.dim) || [];
    const nExp = dims.length > 0 ? dims[0].size : msg.data.length;
    const data = typeof msg.data === "string" ? [] : msg.data;
    const goal = this.goal || (this.path.length ? this.path[this.path.length - 1] : null);
    let gx = null;
    let gy = null;
    if (goal) {
      ({ gx, gy } = worldToGrid(info, goal.x, goal.y));
    }
    const expanded = data.slice(0, nExp);
    const frontier = data.slice(nExp);
    let maxD = 1;
    if (gx !== null) {
      for (const idx of expanded) {
        const dx = (idx % info.width) + 0.5 - gx;
        const dy = Math.floor(idx / info.width) + 0.5 - gy;
        maxD = Math.max(maxD, Math.hypot(dx, dy));
      }
    }
    const canvas = new OffscreenCanvas(info.width, info.height);
    const ctx = canvas.getContext("2d");
    const image = ctx.createImageData(info.width, info.height);
    // Reveal the expansion in its order over about 1.5 s (90 frames), as the lab's animation.
    this.search = {
      expanded, frontier, gx, gy, maxD, canvas, ctx, image, shown: 0,
      perFrame: Math.max(1, Math.ceil(expanded.length / 90)), done: false,
    };
    this.layers.search = canvas;
    this.dirty = true;
  }

  _advanceSearch() {
    const s = this.search;
    if (!s || s.done) return;
    const info = this.map;
    const px = s.image.data;
    const end = Math.min(s.expanded.length, s.shown + s.perFrame);
    for (let k = s.shown; k < end; k++) {
      const idx = s.expanded[k];
      if (idx < 0 || idx >= info.width * info.height) continue;
      let r = 230;
      let g = 160;
      if (s.gx !== null) {
        const d = Math.hypot((idx % info.width) + 0.5 - s.gx, Math.floor(idx / info.width) + 0.5 - s.gy);
        const t = Math.min(1, d / s.maxD); // 0 near the goal (green) .. 1 far (red)
        r = Math.round(40 + 200 * t);
        g = Math.round(200 - 160 * t);
      }
      const i = idx * 4;
      px[i] = r; px[i + 1] = g; px[i + 2] = 40; px[i + 3] = 150;
    }
    s.shown = end;
    if (s.shown >= s.expanded.length) {
      for (const idx of s.frontier) {
        if (idx < 0 || idx >= info.width * info.height) continue;
        const i = idx * 4;
        px[i] = FRONTIER[0]; px[i + 1] = FRONTIER[1]; px[i + 2] = FRONTIER[2]; px[i + 3] = 120;
      }
      s.done = true;
    }
    s.ctx.putImageData(s.image, 0, 0);
  }

  setPath(msg) {
    const path = (msg.poses || []).map((p) => ({ x: p.pose.position.x, y: p.pose.position.y }));
    // A new plan for the goal already flown is a replan: the path it replaces stays, faded.
    if (this.keepReplaced && this.pathIsForGoal && this.path.length >= 2 && path.length >= 2) {
      this.replaced.unshift(this.path);
      this.replaced.length = Math.min(this.replaced.length, REPLACED_PATHS);
      this.replans += 1;
    }
    this.path = path;
    this.pathIsForGoal = path.length >= 2;
    this.dirty = true;
  }

  /** sensor_msgs/LaserScan in rosbridge form; its beams are drawn from the drone's pose. */
  setScan(msg) {
    const n = (msg.ranges || []).length;
    const angles = [];
    for (let k = 0; k < n; k++) angles.push(msg.angle_min + k * msg.angle_increment);
    // null is what rosbridge sends for inf (nothing within range_max) and NaN
    this.scan = { angles, ranges: msg.ranges, rangeMin: msg.range_min, rangeMax: msg.range_max };
    this.dirty = true;
  }

  /** The beams of the latest scan from the drone, metres: [{x0, y0, x1, y1, hit}], a beam
   * that met nothing (no reading, or one at range_max) drawn to range_max; readings below
   * range_min are none (LaserScan says to discard them). */
  beams() {
    const s = this.scan;
    const d = this.drone;
    if (!s || !d) return [];
    const out = [];
    s.angles.forEach((a, k) => {
      const r = s.ranges[k];
      const reading = typeof r === "number" && Number.isFinite(r);
      if (reading && r < s.rangeMin) return;
      const hit = reading && r < s.rangeMax;
      const len = hit ? r : s.rangeMax;
      const t = d.yaw + a; // the beams turn with the drone's heading
      out.push({ x0: d.x, y0: d.y, x1: d.x + len * Math.cos(t), y1: d.y + len * Math.sin(t), hit });
    });
    return out;
  }

  /** nav_msgs/GridCells of frontier cell centres, painted into a layer of the map's cells. */
  setFrontiers(msg) {
    const info = this.map;
    if (!info) return;
    const cells = (msg.cells || []).map((p) => ({ x: p.x, y: p.y }));
    const canvas = new OffscreenCanvas(info.width, info.height);
    const ctx = canvas.getContext("2d");
    const image = ctx.createImageData(info.width, info.height);
    const px = image.data;
    for (const c of cells) {
      const { gx, gy } = worldToGrid(info, c.x, c.y);
      const i = Math.floor(gx);
      const j = Math.floor(gy);
      if (i < 0 || j < 0 || i >= info.width || j >= info.height) continue;
      const k = (i + info.width * j) * 4;
      px[k] = MAP_FRONTIER[0]; px[k + 1] = MAP_FRONTIER[1]; px[k + 2] = MAP_FRONTIER[2]; px[k + 3] = 210;
    }
    ctx.putImageData(image, 0, 0);
    this.frontiers = cells;
    this.layers.frontiers = canvas;
    this.dirty = true;
  }

  // A Bug navigator's hit points (red) and leave points (green), [[x, y], ...] in metres.
  setBugPoints(hits, leaves) {
    const points = (list) => (Array.isArray(list) ? list : []).map(([x, y]) => ({ x, y }));
    this.bug = { hits: points(hits), leaves: points(leaves) };
    this.dirty = true;
  }

  setWaypoint(v) {
    this.waypoint = v ? { x: v.x, y: v.y, z: v.z } : null;
    this.dirty = true;
  }

  setGoal(v) {
    const g = this.goal;
    const near = (a, b) => Math.abs(a - b) < 1e-6;
    const same = g && v && near(g.x, v.x) && near(g.y, v.y) && near(g.z, v.z);
    if (!same) {
      // another goal: the paths replaced for the last one go, and its path is no replan
      this.replaced = [];
      this.replans = 0;
      this.pathIsForGoal = false;
    }
    this.goal = v ? { x: v.x, y: v.y, z: v.z } : null;
    this.dirty = true;
  }

  setDrone(pose) {
    this.drone = pose;
    const last = this.trail[this.trail.length - 1];
    if (!last || Math.hypot(last.x - pose.x, last.y - pose.y) > 0.02) {
      this.trail.push({ x: pose.x, y: pose.y });
      if (this.trail.length > TRAIL_POINTS) this.trail.shift();
    }
    this.dirty = true;
  }

  setCage(cage) {
    this.cage = cage;
    this.dirty = true;
  }

  _paintGrid(info, data, paint) {
    const canvas = new OffscreenCanvas(info.width, info.height);
    const ctx = canvas.getContext("2d");
    const image = ctx.createImageData(info.width, info.height);
    const px = image.data;
    // ImageData row 0 is the map's row 0 (bottom); the y-flipping world transform puts it down.
    for (let k = 0, i = 0; k < data.length; k++, i += 4) paint(data[k], px, i);
    ctx.putImageData(image, 0, 0);
    return canvas;
  }

  // --- camera ----------------------------------------------------------------------------

  _resize() {
    if (fitCanvas(this.canvas)) {
      if (!this.userMoved) this.fit();
      this.dirty = true;
    }
  }

  fit() {
    const m = this.map;
    const cw = this.canvas.clientWidth || 1;
    const ch = this.canvas.clientHeight || 1;
    if (!m) return;
    const b = gridBounds(m);
    const ww = b.x1 - b.x0;
    const wh = b.y1 - b.y0;
    this.cam = { cx: b.x0 + ww / 2, cy: b.y0 + wh / 2, scale: 0.9 * Math.min(cw / ww, ch / wh) };
    this.userMoved = false;
    this.dirty = true;
  }

  /** CSS pixel -> world metres. */
  toWorld(px, py) {
    const c = this.cam;
    return {
      x: c.cx + (px - this.canvas.clientWidth / 2) / c.scale,
      y: c.cy - (py - this.canvas.clientHeight / 2) / c.scale,
    };
  }

  /** World metres -> CSS pixel. */
  toScreen(x, y) {
    const c = this.cam;
    return [
      (x - c.cx) * c.scale + this.canvas.clientWidth / 2,
      this.canvas.clientHeight / 2 - (y - c.cy) * c.scale,
    ];
  }

  _bindMouse() {
    const cv = this.canvas;
    let drag = null;
    cv.addEventListener("pointerdown", (e) => {
      drag = { x: e.offsetX, y: e.offsetY, cx: this.cam.cx, cy: this.cam.cy, moved: false };
      cv.setPointerCapture(e.pointerId);
    });
    cv.addEventListener("pointermove", (e) => {
      const w = this.toWorld(e.offsetX, e.offsetY);
      if (this.onCursor) this.onCursor(w);
      if (!drag) return;
      const dx = e.offsetX - drag.x;
      const dy = e.offsetY - drag.y;
      if (Math.hypot(dx, dy) > 4) drag.moved = true;
      if (drag.moved) {
        this.cam.cx = drag.cx - dx / this.cam.scale;
        this.cam.cy = drag.cy + dy / this.cam.scale;
        this.userMoved = true;
        this.dirty = true;
      }
    });
    cv.addEventListener("pointerup", (e) => {
      if (drag && !drag.moved && this.onClickWorld) this.onClickWorld(this.toWorld(e.offsetX, e.offsetY));
      drag = null;
    });
    cv.addEventListener("wheel", (e) => {
      e.preventDefault();
      const before = this.toWorld(e.offsetX, e.offsetY);
      this.cam.scale *= Math.exp(-e.deltaY * 0.0015);
      const after = this.toWorld(e.offsetX, e.offsetY);
      this.cam.cx += before.x - after.x;
      this.cam.cy += before.y - after.y;
      this.userMoved = true;
      this.dirty = true;
    }, { passive: false });
  }

  // --- drawing ---------------------------------------------------------------------------

  _frame(t) {
    const start = performance.now();
    this.dirty = false;
    if (this.search && !this.search.done) {
      this._advanceSearch();
      this.dirty = true; // keep animating
    }
    this.draw();
    const took = performance.now() - start;
    this.frameTimes.push(took);
    if (this.lastFrame !== null) this.frameIntervals.push(t - this.lastFrame);
    this.lastFrame = t;
    if (this.frameTimes.length > 1200) this.frameTimes.shift();
    if (this.frameIntervals.length > 1200) this.frameIntervals.shift();
  }

  /** Frame statistics: draw times and intervals between drawn frames, milliseconds. */
  stats() {
    const summary = (xs) => {
      if (!xs.length) return { n: 0 };
      const s = [...xs].sort((a, b) => a - b);
      return {
        n: s.length,
        mean: s.reduce((a, b) => a + b, 0) / s.length,
        p95: s[Math.min(s.length - 1, Math.floor(0.95 * s.length))],
        max: s[s.length - 1],
      };
    };
    return { draw: summary(this.frameTimes), interval: summary(this.frameIntervals) };
  }

  resetStats() {
    this.frameTimes = [];
    this.frameIntervals = [];
    this.lastFrame = null;
  }

  draw() {
    const ctx = this.ctx;
    const [dpr, cw, ch] = clearCanvas(this.canvas, ctx);
    const m = this.map;
    if (m) {
      const c = this.cam;
      // world -> CSS pixels, y up
      ctx.setTransform(
        dpr * c.scale, 0, 0, -dpr * c.scale,
        dpr * (cw / 2 - c.cx * c.scale), dpr * (ch / 2 + c.cy * c.scale),
      );
      ctx.imageSmoothingEnabled = false;
      const ww = m.width * m.resolution;
      const wh = m.height * m.resolution;
      // the map's own frame: cell (0, 0) at the origin, turned by the origin's yaw (REP 103)
      ctx.translate(m.ox, m.oy);
      ctx.rotate(m.yaw || 0);
      ctx.drawImage(this.layers.map, 0, 0, ww, wh);
      if (this.showInflated && this.layers.inflated) ctx.drawImage(this.layers.inflated, 0, 0, ww, wh);
      if (this.showSearch && this.layers.search) ctx.drawImage(this.layers.search, 0, 0, ww, wh);
      if (this.showFrontiers && this.layers.frontiers) ctx.drawImage(this.layers.frontiers, 0, 0, ww, wh);
      ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    }
    this._drawGrid(cw, ch);
    this._drawCage();
    if (this.showBeams) this._drawBeams();
    this._drawPath();
    this._drawMarkers();
    this._drawDrone();
  }

  _drawGrid(cw, ch) {
    const ctx = this.ctx;
    const s = this.cam.scale;
    const step = niceStep(40 / s);
    const tl = this.toWorld(0, 0);
    const br = this.toWorld(cw, ch);
    ctx.lineWidth = 1;
    ctx.strokeStyle = "rgba(60,70,90,0.18)";
    ctx.beginPath();
    for (let x = Math.ceil(tl.x / step) * step; x <= br.x; x += step) {
      const [sx] = this.toScreen(x, 0);
      ctx.moveTo(Math.round(sx) + 0.5, 0);
      ctx.lineTo(Math.round(sx) + 0.5, ch);
    }
    for (let y = Math.ceil(br.y / step) * step; y <= tl.y; y += step) {
      const [, sy] = this.toScreen(0, y);
      ctx.moveTo(0, Math.round(sy) + 0.5);
      ctx.lineTo(cw, Math.round(sy) + 0.5);
    }
    ctx.stroke();
    // axes through the world origin: x red, y green, as ROS's RViz draws them
    const [ox, oy] = this.toScreen(0, 0);
    ctx.lineWidth = 1.5;
    ctx.strokeStyle = "rgba(200,40,40,0.8)";
    ctx.beginPath(); ctx.moveTo(0, oy); ctx.lineTo(cw, oy); ctx.stroke();
    ctx.strokeStyle = "rgba(30,150,60,0.8)";
    ctx.beginPath(); ctx.moveTo(ox, 0); ctx.lineTo(ox, ch); ctx.stroke();
    // labels, metres
    ctx.fillStyle = "#333";
    ctx.font = "11px 'DejaVu Sans', sans-serif";
    const digits = step < 1 ? Math.ceil(-Math.log10(step)) : 0;
    ctx.textAlign = "center";
    ctx.textBaseline = "bottom";
    for (let x = Math.ceil(tl.x / step) * step; x <= br.x; x += step) {
      const [sx] = this.toScreen(x, 0);
      ctx.fillText(x.toFixed(digits), sx, ch - 3);
    }
    ctx.textAlign = "left";
    ctx.textBaseline = "middle";
    for (let y = Math.ceil(br.y / step) * step; y <= tl.y; y += step) {
      const [, sy] = this.toScreen(0, y);
      ctx.fillText(y.toFixed(digits), 4, sy);
    }
    ctx.fillText("x [m]", cw - 40, oy - 10);
    ctx.textAlign = "center";
    ctx.fillText("y [m]", ox + 20, 40);
  }

  _drawCage() {
    if (!this.cage) return;
    const ctx = this.ctx;
    const [x0, y0] = this.toScreen(this.cage.x0, this.cage.y1);
    const [x1, y1] = this.toScreen(this.cage.x1, this.cage.y0);
    ctx.save();
    ctx.setLineDash([8, 5]);
    ctx.lineWidth = 2;
    // a cage switched off is still shown, faintly: it comes back when switched on
    ctx.strokeStyle = this.cageOn ? "#d22" : "rgba(220,34,34,0.3)";
    ctx.strokeRect(x0, y0, x1 - x0, y1 - y0);
    ctx.restore();
  }

  // One line through points in metres ({x, y}), in the current stroke style.
  _strokeLine(points) {
    const ctx = this.ctx;
    ctx.beginPath();
    points.forEach((p, k) => {
      const [sx, sy] = this.toScreen(p.x, p.y);
      if (k === 0) ctx.moveTo(sx, sy);
      else ctx.lineTo(sx, sy);
    });
    ctx.stroke();
  }

  _drawBeams() {
    const beams = this.beams();
    if (!beams.length) return;
    const ctx = this.ctx;
    ctx.save();
    // a lidar's hundreds of beams would paint a solid fan: thinner lines and dots then
    const dense = beams.length > 64;
    ctx.lineWidth = dense ? 0.75 : 2;
    // beams that met an obstacle: solid, with a dot where they ended
    ctx.strokeStyle = BEAM;
    ctx.beginPath();
    for (const b of beams.filter((b) => b.hit)) {
      ctx.moveTo(...this.toScreen(b.x0, b.y0));
      ctx.lineTo(...this.toScreen(b.x1, b.y1));
    }
    ctx.stroke();
    // beams that met nothing within range_max: thin and dashed, to where they give up
    ctx.lineWidth = 1;
    ctx.setLineDash([4, 4]);
    ctx.strokeStyle = BEAM_MISS;
    ctx.beginPath();
    for (const b of beams.filter((b) => !b.hit)) {
      ctx.moveTo(...this.toScreen(b.x0, b.y0));
      ctx.lineTo(...this.toScreen(b.x1, b.y1));
    }
    ctx.stroke();
    ctx.setLineDash([]);
    ctx.fillStyle = BEAM_END;
    for (const b of beams.filter((b) => b.hit)) {
      const [sx, sy] = this.toScreen(b.x1, b.y1);
      ctx.beginPath(); ctx.arc(sx, sy, dense ? 1.5 : 3, 0, 2 * Math.PI); ctx.fill();
    }
    ctx.restore();
  }

  _drawPath() {
    const ctx = this.ctx;
    ctx.lineJoin = "round";
    // the paths replanning replaced, dashed, fainter the older (drawn first, under the newer)
    for (let k = this.replaced.length - 1; k >= 0; k--) {
      if (this.replaced[k].length < 2) continue;
      ctx.lineWidth = 2;
      ctx.strokeStyle = `rgba(224,33,138,${(0.45 - 0.1 * k).toFixed(2)})`;
      ctx.setLineDash([6, 4]);
      this._strokeLine(this.replaced[k]);
    }
    ctx.setLineDash([]);
    if (this.path.length < 2) return;
    ctx.lineWidth = 3;
    ctx.strokeStyle = "#e0218a";
    this._strokeLine(this.path);
    ctx.fillStyle = "#e0218a";
    for (const p of this.path) {
      const [sx, sy] = this.toScreen(p.x, p.y);
      ctx.beginPath(); ctx.arc(sx, sy, 3, 0, 2 * Math.PI); ctx.fill();
    }
  }

  _drawMarkers() {
    const ctx = this.ctx;
    const r = Math.max(6, 0.35 * this.cam.scale);
    if (this.goal) {
      const [sx, sy] = this.toScreen(this.goal.x, this.goal.y);
      ctx.lineWidth = 2.5;
      ctx.strokeStyle = "#e0218a";
      ctx.beginPath();
      ctx.moveTo(sx - r, sy - r); ctx.lineTo(sx + r, sy + r);
      ctx.moveTo(sx - r, sy + r); ctx.lineTo(sx + r, sy - r);
      ctx.stroke();
    }
    for (const [list, colour] of [[this.bug.hits, "#d22"], [this.bug.leaves, "#1a9a3a"]]) {
      for (const p of list) {
        const [sx, sy] = this.toScreen(p.x, p.y);
        ctx.fillStyle = colour;
        ctx.strokeStyle = "#222";
        ctx.lineWidth = 1.5;
        ctx.beginPath(); ctx.arc(sx, sy, 0.6 * r, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
      }
    }
    if (this.waypoint) {
      const [sx, sy] = this.toScreen(this.waypoint.x, this.waypoint.y);
      ctx.fillStyle = "rgba(128,128,128,0.85)";
      ctx.strokeStyle = "#444";
      ctx.lineWidth = 1.5;
      ctx.beginPath(); ctx.arc(sx, sy, r, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    }
  }

  _drawDrone() {
    const ctx = this.ctx;
    if (this.trail.length > 1) {
      ctx.lineWidth = 2;
      ctx.strokeStyle = "rgba(31,170,58,0.55)";
      this._strokeLine(this.trail);
    }
    const d = this.drone;
    if (!d) return;
    const [sx, sy] = this.toScreen(d.x, d.y);
    const r = Math.max(7, 0.4 * this.cam.scale);
    ctx.fillStyle = "#1faa3a";
    ctx.strokeStyle = "#0b5e1e";
    ctx.lineWidth = 2;
    ctx.beginPath(); ctx.arc(sx, sy, r, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    // heading: yaw 0 looks along +x; screen y grows downwards
    ctx.beginPath();
    ctx.moveTo(sx, sy);
    ctx.lineTo(sx + 2 * r * Math.cos(d.yaw), sy - 2 * r * Math.sin(d.yaw));
    ctx.strokeStyle = "#0b5e1e";
    ctx.lineWidth = 3;
    ctx.stroke();
  }
}
