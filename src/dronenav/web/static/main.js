// The page: a rosbridge client that draws the drone's world and acts on it.

import { Ros, bytesToB64, yawOf } from "./ros.js";
import { MapView, gridBounds } from "./view.js";
import { Editor } from "./editor.js";
import { GraphPanel } from "./graph.js";
import { LogPanel, LEVEL_NAMES } from "./log.js";

const $ = (id) => document.getElementById(id);

function say(text, isError = false, where = "message") {
  const el = $(where);
  el.textContent = text;
  el.classList.toggle("error", isError);
}

/** Set a parameter through rosapi: the value travels as JSON text, as rosapi expects. */
export async function setParam(ros, name, value) {
  await ros.callService("/rosapi/set_param", { name, value: JSON.stringify(value) });
}

/** A parameter through rosapi, or `fallback` when unset or unreadable. */
export async function getParam(ros, name, fallback = null) {
  try {
    const res = await ros.callService("/rosapi/get_param", { name, default: "null" });
    const value = JSON.parse(res.value);
    return value === null || value === "" ? fallback : value;
  } catch (err) {
    return fallback;
  }
}

async function main() {
  const config = await (await fetch("/config.json")).json();
  // A stack open beyond this machine has a token; the page was opened with it (?token=...),
  // and the bridge needs it too (its HTTP requests carry it in the cookie the server set).
  const token = new URLSearchParams(location.search).get("token");
  const query = token ? `/?token=${encodeURIComponent(token)}` : "";
  const ros = new Ros(`ws://${location.hostname}:${config.bridge_port}${query}`);
  const view = new MapView($("view"));
  const log = new LogPanel($("log-table"), $("log-level"), $("log-node"), $("log-clear"));
  const graph = new GraphPanel(ros, $("graph"), $("node-details"), $("graph-hide-rosout"), $("graph-hide-bridge"));
  const editor = new Editor(ros, $("ed-canvas"), (t, e) => say(t, e, "ed-message"));

  // pages, tests and the screenshot tool can reach the live objects
  window.dronenav = { ros, view, editor, graph, log, config, state: {} };

  // --- tabs -------------------------------------------------------------------------------
  for (const btn of document.querySelectorAll("#tabs button")) {
    btn.addEventListener("click", () => {
      for (const b of document.querySelectorAll("#tabs button")) b.classList.toggle("active", b === btn);
      for (const s of document.querySelectorAll(".tab")) s.classList.toggle("active", s.id === `tab-${btn.dataset.tab}`);
      if (btn.dataset.tab === "graph") graph.refresh();
      if (btn.dataset.tab === "editor") editor.resize();
      if (btn.dataset.tab === "fly") view.dirty = true;
    });
  }

  // --- connection -------------------------------------------------------------------------
  ros.addEventListener("connection", () => {
    $("connection").textContent = `bridge :${config.bridge_port}`;
    $("connection").className = "badge on";
    window.dronenav.settings = loadSettings(); // tests may wait for it
  });
  ros.addEventListener("close", () => {
    $("connection").textContent = "disconnected";
    $("connection").className = "badge off";
  });

  // --- what the stack publishes -------------------------------------------------------------
  const status = { state: "?", pos: null, goal: null, sim: null };
  let gpsCount = 0;
  window.dronenav.gpsCount = () => gpsCount;
  const showStatus = () => {
    const st = $("st-state");
    st.textContent = status.state;
    st.className = status.state;
    const p = status.pos;
    $("st-pos").textContent = p ? `(${p.x.toFixed(2)}, ${p.y.toFixed(2)}, ${p.z.toFixed(2)}) m` : "?";
    $("st-goal").textContent =
      p && status.goal
        ? `${Math.hypot(status.goal.x - p.x, status.goal.y - p.y, status.goal.z - p.z).toFixed(2)} m`
        : "-";
    const s = status.sim;
    // a wall clock counts epoch seconds: show them as a time of day
    const t = s && (s.time > 1e8 ? new Date(s.time * 1000).toLocaleTimeString() : `t=${s.time.toFixed(1)} s`);
    $("st-sim").textContent = s ? `${s.paused ? "paused" : "running"} ${s.speed}x ${t}` : "?";
    window.dronenav.state = { ...status };
  };

  ros.subscribe("/map", "nav_msgs/OccupancyGrid", (msg) => {
    view.setMap(msg);
    editor.currentMap = msg;
    loadCage();
    // whoever changed the map (this page, another one, `dronenav service call /change_map`),
    // the list shows the one map_server flies
    getParam(ros, "/map_server/map_file", null).then((file) => { if (file) selectMap(file); });
  });
  ros.subscribe("/uav/planner/inflated", "nav_msgs/OccupancyGrid", (msg) => view.setInflated(msg));
  ros.subscribe("/uav/planner/search", "std_msgs/Int32MultiArray", (msg) => view.setSearch(msg));
  // The sensor's layers (and replaced paths) join the legend and the toggles once they are
  // there: a stack that runs no sensor shows the page as it was.
  const reveal = (layer) => {
    for (const el of document.querySelectorAll(`[data-layer="${layer}"]`)) el.hidden = false;
  };
  const showReplans = () => {
    $("st-replans").textContent = String(view.replans);
    if (view.replans > 0) reveal("replaced");
  };
  ros.subscribe("/uav/path", "nav_msgs/Path", (msg) => {
    view.setPath(msg);
    showReplans();
  });
  // The range sensor's beams, when it runs (map_source:=sensed, or a Bug navigator): it scans
  // at 10 Hz; the page takes at most 10 (throttle_rate is in milliseconds), the latest only.
  let scanCount = 0;
  window.dronenav.scanCount = () => scanCount;
  ros.subscribe(
    "/uav/sensors/scan",
    "sensor_msgs/LaserScan",
    (msg) => {
      scanCount += 1;
      view.setScan(msg);
      reveal("beams");
    },
    { throttle_rate: 100, queue_length: 1 },
  );
  // The frontiers slam_mapping finds with each map it builds (the explorer's rule).
  ros.subscribe(
    "/slam_mapping/frontiers",
    "nav_msgs/GridCells",
    (msg) => {
      view.setFrontiers(msg);
      reveal("frontiers");
    },
    { queue_length: 1 },
  );
  ros.subscribe("/uav/input/position_request", "geometry_msgs/Vector3", (v) => view.setWaypoint(v));
  ros.subscribe("/uav/input/goal", "geometry_msgs/Vector3", (v) => {
    view.setGoal(v);
    status.goal = v;
    showStatus();
    showReplans();
  });
  // the simulator publishes at 100 Hz; the page needs 20 (throttle_rate is in milliseconds)
  ros.subscribe(
    "/uav/sensors/gps",
    "geometry_msgs/PoseStamped",
    (msg) => {
      gpsCount += 1;
      const p = msg.pose.position;
      view.setDrone({ x: p.x, y: p.y, z: p.z, yaw: yawOf(msg.pose.orientation) });
      status.pos = { x: p.x, y: p.y, z: p.z };
      showStatus();
    },
    { throttle_rate: 50, queue_length: 1 },
  );
  ros.subscribe("/uav/state", "std_msgs/String", (msg) => {
    status.state = msg.data;
    showStatus();
  });
  ros.subscribe("/sim/status", "std_msgs/String", (msg) => {
    try {
      status.sim = JSON.parse(msg.data);
    } catch (err) {
      return;
    }
    $("pause").textContent = status.sim.paused ? "Resume" : "Pause";
    const speed = String(status.sim.speed);
    if (![...$("speed").options].some((o) => o.value === speed)) {
      const opt = document.createElement("option");
      opt.value = speed;
      opt.textContent = `${speed}x`;
      $("speed").appendChild(opt);
    }
    $("speed").value = speed;
    showStatus();
  });
  ros.subscribe("/uav/sensors/collision", "std_msgs/Bool", (msg) => {
    if (msg.data) say("collision!", true);
  });
  // The planner's state beside the drone's: a goal sent from this page shows "planning..." at
  // once (the first plan may take seconds while the planners compile), until the planner's
  // status speaks of that goal. A refused goal, or one the drone stops short of, is said in
  // full on the message line: the status line's last /rosout entry is cut to the window's width.
  let pendingGoal = null;
  const sameGoal = (a, b) =>
    Array.isArray(a) && b && Math.abs(a[0] - b.x) < 1e-6 && Math.abs(a[1] - b.y) < 1e-6 && Math.abs(a[2] - b.z) < 1e-6;
  const showPlanner = (state, text) => {
    const el = $("st-planner");
    el.textContent = text;
    el.className = state;
    window.dronenav.planner = { state, text };
  };
  window.dronenav.planner = { state: "?", text: "?" };
  // A Bug navigator flies in place of the planner: the planner's settings do nothing then.
  const PLANNING_FIELDS = ["planner", "safe-distance", "apply-planning"];
  const showNavigator = (navigator) => {
    for (const id of PLANNING_FIELDS) {
      const el = $(id);
      if (el.dataset.title === undefined) el.dataset.title = el.title || "";
      el.disabled = Boolean(navigator);
      el.title = navigator ? `${navigator} flies in place of the planner` : el.dataset.title;
    }
  };
  const plannerText = (st) => {
    // A Bug navigator (navigator:=bug1) flies in place of the planner: its mode and points.
    if (st.navigator && st.state === "following") {
      const n = (st.hit_points || []).length;
      const m = (st.leave_points || []).length;
      return `${st.navigator}: ${st.mode || "motion-to-goal"} (hit points ${n}, leave points ${m})`;
    }
    if (st.state === "following") return `following waypoint ${st.waypoint + 1} of ${st.waypoints}`;
    if (st.state === "waiting" || st.state === "planning") return st.reason || st.state;
    return st.state;
  };
  ros.subscribe("/uav/planner/status", "std_msgs/String", (msg) => {
    let st;
    try {
      st = JSON.parse(msg.data);
    } catch (err) {
      return;
    }
    if (pendingGoal && !sameGoal(st.goal, pendingGoal)) return; // news of an earlier goal
    const fresh = pendingGoal !== null;
    pendingGoal = null;
    showPlanner(st.state, plannerText(st));
    view.setBugPoints(st.hit_points, st.leave_points);
    showNavigator(st.navigator);
    // a goal sent before this page opened (from a terminal, a bag) is known from the status
    if (Array.isArray(st.goal) && st.goal.length === 3 && !sameGoal(st.goal, status.goal)) {
      status.goal = { x: st.goal[0], y: st.goal[1], z: st.goal[2] };
      view.setGoal(status.goal);
      showStatus();
    }
    if (st.navigator && view.keepReplaced) {
      // a Bug navigator's /uav/path is its track, growing: it replaces no plan
      view.keepReplaced = false;
      view.replaced = [];
      view.replans = 0;
      showReplans();
    }
    const g = Array.isArray(st.goal) ? ` (${st.goal.join(", ")})` : "";
    if (st.state === "failed") say(`no plan to the goal${g}: ${st.reason}`, true);
    else if (st.state === "reached") say(st.reason ? `goal${g} reached: ${st.reason}` : `goal${g} reached`);
    else if (st.state === "following" && st.reason && fresh) say(st.reason);
  });
  ros.subscribe("/rosout", "rosgraph_msgs/Log", (msg) => {
    log.add(msg);
    const level = LEVEL_NAMES[msg.level] || String(msg.level);
    const line = `[${level}] ${msg.name}: ${msg.msg}`;
    $("st-log").textContent = line;
    $("st-log").title = line; // the whole line on hover when it is cut
  }, { queue_length: 200 });

  // --- acting ------------------------------------------------------------------------------
  view.onCursor = (w) => {
    $("cursor").textContent = `x ${w.x.toFixed(2)}  y ${w.y.toFixed(2)} m`;
  };
  const sendGoal = (x, y) => {
    const z = parseFloat($("altitude").value);
    if (!(z > 0)) {
      say(`goal altitude must be > 0 m, got ${$("altitude").value}`, true);
      return;
    }
    if (!Number.isFinite(x) || !Number.isFinite(y)) {
      say("goal x and y must be numbers of metres", true);
      return;
    }
    const goal = { x: Math.round(x * 100) / 100, y: Math.round(y * 100) / 100, z };
    ros.publish("/uav/input/goal", "geometry_msgs/Vector3", goal);
    $("goal-x").value = goal.x;
    $("goal-y").value = goal.y;
    // shown at once, not when the bridge echoes it back (after the planner's first plan)
    view.setGoal(goal);
    status.goal = goal;
    showStatus();
    showReplans();
    pendingGoal = goal;
    showPlanner("planning", "planning...");
    say(`goal (${goal.x}, ${goal.y}, ${goal.z}) sent on /uav/input/goal; planning...`);
  };
  view.onClickWorld = (w) => sendGoal(w.x, w.y);
  $("send-goal").addEventListener("click", () => sendGoal(parseFloat($("goal-x").value), parseFloat($("goal-y").value)));
  $("cage-on").addEventListener("change", async (e) => {
    try {
      const res = await ros.callService("/state_safety/toggle_cage", { data: e.target.checked });
      say(res.message, !res.success);
      view.cageOn = e.target.checked;
      view.dirty = true;
    } catch (err) {
      say(String(err.message || err), true);
    }
  });
  $("fit").addEventListener("click", () => view.fit());
  $("show-search").addEventListener("change", (e) => { view.showSearch = e.target.checked; view.dirty = true; });
  $("show-inflated").addEventListener("change", (e) => { view.showInflated = e.target.checked; view.dirty = true; });
  $("show-beams").addEventListener("change", (e) => { view.showBeams = e.target.checked; view.dirty = true; });
  $("show-frontiers").addEventListener("change", (e) => { view.showFrontiers = e.target.checked; view.dirty = true; });

  for (const name of config.planners) {
    const opt = document.createElement("option");
    opt.value = opt.textContent = name;
    $("planner").appendChild(opt);
  }
  $("planner").value = config.planner;
  $("safe-distance").value = config.safe_distance;
  $("altitude").value = config.altitude;

  async function loadSettings() {
    // The stack's values, except in a field the user changed while they were on their way:
    // an answer that arrives after an edit must not undo it.
    const shown = { sd: $("safe-distance").value, planner: $("planner").value };
    const sd = await getParam(ros, "/path_planner/safe_distance", config.safe_distance);
    const planner = await getParam(ros, "/path_planner/planner", config.planner);
    if ($("safe-distance").value === shown.sd) $("safe-distance").value = sd;
    // a name the list does not offer (a refused one, on its way back) would blank the list
    const offered = [...$("planner").options].some((o) => o.value === planner);
    if ($("planner").value === shown.planner && offered) $("planner").value = planner;
  }

  async function loadCage() {
    const m = view.map;
    if (!m) return;
    // a half extent that is not set means the map's bounds, as state_safety reads it
    const x = await getParam(ros, "/state_safety/virtual_cage/x", null);
    const y = await getParam(ros, "/state_safety/virtual_cage/y", null);
    const b = gridBounds(m);
    view.setCage({
      x0: x === null ? b.x0 : -Number(x),
      x1: x === null ? b.x1 : Number(x),
      y0: y === null ? b.y0 : -Number(y),
      y1: y === null ? b.y1 : Number(y),
    });
  }

  $("apply-planning").addEventListener("click", async () => {
    const field = $("safe-distance");
    const text = field.value.trim();
    // an empty field is no number (Number("") is 0): say so rather than apply 0
    if (text === "") {
      const what = field.validity.badInput ? "is not a number" : "is empty";
      say(`safe distance ${what}: give a whole number of cells >= 0 (e.g. 1)`, true);
      return;
    }
    const sd = Number(text);
    if (!Number.isInteger(sd) || sd < 0) {
      say(`safe distance must be a whole number of cells >= 0, got ${$("safe-distance").value}`, true);
      return;
    }
    try {
      await setParam(ros, "/path_planner/safe_distance", sd);
      await setParam(ros, "/path_planner/planner", $("planner").value);
      const res = await ros.callService("/path_planner/reconfigure", {});
      say(res.success ? `planner: ${res.message || "reconfigured"}` : `planner refused: ${res.message}`, !res.success);
      // refused, the planner set its parameters back: the fields show what it runs with
      if (!res.success) await loadSettings();
    } catch (err) {
      say(String(err.message || err), true);
    }
  });

  $("pause").addEventListener("click", async () => {
    const pause = !(status.sim && status.sim.paused);
    try {
      const res = await ros.callService("/sim/pause", { data: pause });
      say(res.message, !res.success);
    } catch (err) {
      say(String(err.message || err), true);
    }
  });
  $("speed").addEventListener("change", () => {
    ros.publish("/sim/speed", "std_msgs/Float64", { data: Number($("speed").value) });
  });

  // --- maps --------------------------------------------------------------------------------
  async function loadMapList(select) {
    const maps = await (await fetch("/api/maps")).json();
    const sel = $("map-select");
    sel.innerHTML = "";
    const placeholder = document.createElement("option");
    placeholder.value = "";
    placeholder.textContent = "(choose a map)";
    sel.appendChild(placeholder);
    for (const root of ["packaged", "maps"]) {
      const group = document.createElement("optgroup");
      group.label = root === "packaged" ? "packaged" : `maps folder (${config.maps_dir})`;
      for (const m of maps.filter((e) => e.root === root)) {
        const opt = document.createElement("option");
        opt.value = m.map_url;
        opt.textContent = m.path;
        group.appendChild(opt);
      }
      sel.appendChild(group);
    }
    if (select) sel.value = select;
    window.dronenav.maps = maps;
    editor.setMapList(maps);
    return maps;
  }

  async function changeMap(mapUrl) {
    try {
      const res = await ros.callService("/change_map", { map_url: mapUrl }, 60000);
      const ok = res.result === 0;
      say(ok ? `map ${mapUrl} loaded` : `map ${mapUrl} refused (LoadMap result ${res.result}); see the log`, !ok);
      return ok;
    } catch (err) {
      say(String(err.message || err), true);
      return false;
    }
  }
  $("map-select").addEventListener("change", (e) => {
    if (e.target.value) changeMap(e.target.value);
  });
  editor.onFly = async (entry) => {
    await loadMapList(entry.map_url);
    document.querySelector('#tabs button[data-tab="fly"]').click();
    return changeMap(entry.map_url);
  };
  window.dronenav.changeMap = changeMap;

  /** Save the map the view shows (the sensed /map when it is built in flight) into the maps
   * folder as map_saver writes it (trinary PGM + YAML: 205 unknown); the server's save_map
   * splits the cells' values. Returns the server's answer, or null. */
  async function saveShownMap(name, overwrite = false) {
    const m = view.map;
    if (!m) {
      say("no map is shown yet", true);
      return null;
    }
    const body = {
      name,
      width: m.width,
      height: m.height,
      resolution: m.resolution,
      origin: [m.ox, m.oy, m.yaw || 0],
      cells: bytesToB64(new Uint8Array(m.data.buffer, m.data.byteOffset, m.data.length)),
      format: "pgm",
      overwrite,
    };
    const res = await fetch("/api/maps", {
      method: "POST",
      headers: { "Content-Type": "application/json" },
      body: JSON.stringify(body),
    });
    const answer = await res.json();
    if (res.status === 409 && !overwrite) {
      if (window.confirm(`A map called "${name}" exists in the maps folder. Overwrite it?`)) return saveShownMap(name, true);
      say(`not saved: ${name} exists`, true);
      return null;
    }
    if (!res.ok) {
      say(`not saved: ${answer.error}`, true);
      return null;
    }
    await loadMapList($("map-select").value); // listed at once, to fly it
    say(`saved the map shown as ${answer.yaml} (${m.width} x ${m.height} cells, PGM + YAML as map_saver)`);
    return answer;
  }
  $("save-map").addEventListener("click", async () => {
    const file = $("map-select").value || config.map_file || "map";
    const stem = file.split("/").pop().replace(/\.ya?ml$/, "");
    // frontiers come from slam_mapping only: the map shown is the one built in flight
    const suggested = `${stem}_${view.frontiers ? "sensed" : "copy"}`;
    const name = window.prompt("Save the map shown into the maps folder as", suggested);
    if (name === null) return;
    try {
      await saveShownMap(name.trim());
    } catch (err) {
      say(`not saved: ${err.message || err}`, true);
    }
  });
  window.dronenav.saveShownMap = saveShownMap;
  window.dronenav.loadMapList = loadMapList;

  /** Select the entry of map `file` (packaged "gap" or "gap.yaml", or a path) in the list. */
  function selectMap(file) {
    const named = file.endsWith(".yaml") ? file : `${file}.yaml`;
    const maps = window.dronenav.maps || [];
    const entry = maps.find((m) => m.map_url === file || m.map_url === named);
    if (entry) $("map-select").value = entry.map_url;
    return Boolean(entry);
  }
  window.dronenav.selectMap = selectMap;

  // the map flown now (config.json asks map_server's ~map_file), packaged or a path
  await loadMapList();
  selectMap(config.map_file);
  ros.connect();
}

main().catch((err) => {
  console.error(err);
  say(`the page failed to start: ${err.message || err}`, true);
});
