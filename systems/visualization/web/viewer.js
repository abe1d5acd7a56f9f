// The dac viewer page: a robot, the constraint's point cloud and zero-level surface, the tool,
// the operator's force and a plot of the level set and (on its own axis, in mm) the clearance,
// drawn with three.js r111 (global THREE) and THREE.OrbitControls.
//
// Two modes, one script:
//   live    messages arrive as server-sent events from /events (ViewerServer);
//   replay  the run is inlined in the page (written by ReplayRecorder, replay_codec.h): a JSON
//           header (the script element "dac-replay-data": steps, scene, which arrays hold the
//           frames', clouds' and surfaces' numbers) and a payload of binary arrays (the element
//           "dac-replay-payload": zlib, base64; inflated by the browser's DecompressionStream),
//           decoded here into the same messages as live (decodeReplay; the C++ twin is
//           DecodeReplay): play/pause, a timeline and a speed; the cloud and surface shown are the
//           latest at or before the shown frame's time.
// Messages: {"type":"scene"|"cloud"|"surface"|"frame", ...} (systems/visualization).
//
// Test hook: with ?test=decode a replay page writes its decoded messages (JSON) into the pre
// element "dac-test-report" and shows nothing else. With ?test=1[&frame=K][&probe_surface=N] the page, once it shows the scene, a cloud,
// a surface and frame K (0-based: of the replay, or of the frames received live; the default K is
// 0), builds a report {"type":"test_report","links","points","surface_triangles" (the arrays
// received),"cloud_t","surface_t","tool","frame","t","drawn","view","tool_probe",
// "surface_probes","level_set_text","clearance_text","plot","nonblank_pixels"}, keeps it as window.dacTestReport, and POSTs it to /message
// (live) or writes it into the pre element "dac-test-report" (replay). Live, it then holds
// frame K. "drawn" is what the renderer drew (renderer.info.render: calls, triangles, points,
// lines) for a frame of each kind of object alone (helpers, robot, surface, points, tool, force,
// trail) and of the whole scene; "tool_probe" and the N "surface_probes" (centroids of N
// triangles of the shown surface) give where the page sees them (normalised device coordinates,
// the pixel) and the colour drawn there; "view" the drawing buffer's size and the camera's aspect;
// "clearance_text" the HUD's clearance (millimetres to 0.1 mm, or —) and "plot" the plot's axes
// ({"level_set":[lo,hi],"clearance_mm":[lo,hi]|null}).
(function () {
  'use strict';

  const BACKGROUND = 0x1d2026;
  const FREE_COLOR = 0x3fbf5f;
  const ENGAGED_COLOR = 0xe04040;
  const TRAIL_POINTS = 900;
  const FORCE_SCALE = 0.02;  // m of arrow per N
  const PLOT_WINDOW = 10.0;  // s of the level-set plot

  const params = new URLSearchParams(window.location.search);
  const testMode = params.get('test') === '1';
  const testFrame = params.has('frame') ? Math.max(0, parseInt(params.get('frame'), 10) || 0) : 0;
  const replayElement = document.getElementById('dac-replay-data');
  const replayMode = replayElement !== null;

  const el = (id) => document.getElementById(id);
  const statusEl = el('dac-status');
  const readoutEl = el('dac-readout');
  const timeModeEl = el('dac-time-mode');
  const levelSetEl = el('dac-level-set');
  const clearanceEl = el('dac-clearance');
  const countsEl = el('dac-counts');

  // ---- three.js scene ------------------------------------------------------------------------
  THREE.Object3D.DefaultUp.set(0, 0, 1);  // z up, as the robot's world
  const container = el('dac-view');
  const renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
  renderer.setPixelRatio(1);
  renderer.setClearColor(BACKGROUND, 1);
  renderer.setSize(window.innerWidth, window.innerHeight);
  container.appendChild(renderer.domElement);

  const world = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(40, window.innerWidth / window.innerHeight, 0.005, 50);
  camera.up.set(0, 0, 1);
  camera.position.set(1.6, -1.6, 1.2);
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.set(0, 0, 0.4);
  controls.update();

  world.add(new THREE.AmbientLight(0xffffff, 0.45));
  const sun = new THREE.DirectionalLight(0xffffff, 0.75);
  sun.position.set(2, -1.5, 3);
  world.add(sun);
  const grid = new THREE.GridHelper(2, 20, 0x555a66, 0x34383f);
  grid.rotation.x = Math.PI / 2;  // the XY plane
  world.add(grid);
  const axes = new THREE.AxesHelper(0.2);
  world.add(axes);

  // Every frame the page shows is drawn by this (the test report measures it).
  function drawScene() {
    renderer.render(world, camera);
  }

  function setAttribute(geometry, name, attribute) {
    if (geometry.setAttribute) geometry.setAttribute(name, attribute);
    else geometry.addAttribute(name, attribute);
  }

  // Robot: one group per link, posed by the frames; a skeleton through the link origins and the
  // tool so that a robot without visual geometry is still seen.
  let linkGroups = [];
  const robot = new THREE.Group();
  world.add(robot);
  const skeletonGeometry = new THREE.BufferGeometry();
  let skeletonPositions = new Float32Array(0);
  const skeleton = new THREE.Line(skeletonGeometry,
                                  new THREE.LineBasicMaterial({color: 0xd0d4dc}));
  skeleton.frustumCulled = false;
  world.add(skeleton);
  const jointGeometry = new THREE.SphereBufferGeometry(0.012, 16, 12);
  const jointMaterial = new THREE.MeshPhongMaterial({color: 0x8c96a8});

  const tool = new THREE.Mesh(new THREE.SphereBufferGeometry(0.008, 20, 14),
                              new THREE.MeshPhongMaterial({color: 0xffd040}));
  tool.visible = false;
  world.add(tool);
  const forceArrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.1,
                                           0x40a0ff, 0.025, 0.015);
  forceArrow.visible = false;
  world.add(forceArrow);

  const trailPositions = new Float32Array(3 * TRAIL_POINTS);
  const trailGeometry = new THREE.BufferGeometry();
  setAttribute(trailGeometry, 'position', new THREE.BufferAttribute(trailPositions, 3));
  trailGeometry.setDrawRange(0, 0);
  const trail = new THREE.Line(trailGeometry, new THREE.LineBasicMaterial({color: 0xffa030}));
  trail.frustumCulled = false;
  world.add(trail);
  let trailCount = 0;

  let cloud = null;    // THREE.Points
  let surface = null;  // THREE.Mesh
  const surfaceMaterial = new THREE.MeshPhongMaterial({
    color: FREE_COLOR, transparent: true, opacity: 0.45, side: THREE.DoubleSide,
    depthWrite: false, shininess: 20});

  // ---- state ----------------------------------------------------------------------------------
  let sceneMessage = null;
  let shownCloud = null;    // the message shown
  let shownSurface = null;
  let shownFrame = null;
  let shownFrameIndex = -1;
  let cameraFitted = false;  // on the first frame (live) or on all frames (replay)

  function makeVisual(v) {
    let geometry;
    if (v.shape === 'box' || v.shape === 'placeholder') {
      geometry = new THREE.BoxBufferGeometry(v.size[0], v.size[1], v.size[2]);
    } else if (v.shape === 'cylinder') {
      geometry = new THREE.CylinderBufferGeometry(v.radius, v.radius, v.length, 28);
      geometry.rotateX(Math.PI / 2);  // three.js cylinders are along y, URDF's along z
    } else if (v.shape === 'sphere') {
      geometry = new THREE.SphereBufferGeometry(v.radius, 24, 16);
    } else if (v.shape === 'mesh') {
      geometry = new THREE.BufferGeometry();
      setAttribute(geometry, 'position',
                   new THREE.BufferAttribute(new Float32Array(v.vertices), 3));
      geometry.setIndex(v.indices);
      geometry.computeVertexNormals();
    } else {
      return null;
    }
    const c = v.color || [0.7, 0.7, 0.7, 1];
    const material = new THREE.MeshPhongMaterial({
      color: new THREE.Color(c[0], c[1], c[2]), transparent: c[3] < 1, opacity: c[3],
      wireframe: v.shape === 'placeholder'});
    const mesh = new THREE.Mesh(geometry, material);
    mesh.matrixAutoUpdate = false;
    if (v.origin && v.origin.length === 16) mesh.matrix.fromArray(v.origin);  // column-major
    return mesh;
  }

  function disposeTree(object) {
    object.traverse((o) => {
      if (o.geometry && o.geometry !== jointGeometry) o.geometry.dispose();
      if (o.material && o.material !== jointMaterial) o.material.dispose();
    });
  }

  // Frames the camera on `box` (grown to hold the scene's region): the target at its centre, the
  // camera on a fixed diagonal far enough for the box's bounding sphere to fit the view.
  function fitCamera(box) {
    const b = box.clone();
    if (sceneMessage && sceneMessage.region && sceneMessage.region.lower &&
        sceneMessage.region.upper) {
      b.expandByPoint(new THREE.Vector3().fromArray(sceneMessage.region.lower));
      b.expandByPoint(new THREE.Vector3().fromArray(sceneMessage.region.upper));
    }
    if (b.isEmpty()) b.set(new THREE.Vector3(-0.3, -0.3, 0), new THREE.Vector3(0.3, 0.3, 0.9));
    const centre = b.getCenter(new THREE.Vector3());
    const radius = Math.max(0.05, 0.5 * b.getSize(new THREE.Vector3()).length());
    const distance = 1.15 * radius / Math.sin(camera.fov * Math.PI / 360);
    controls.target.copy(centre);
    camera.position.copy(centre).add(new THREE.Vector3(0.62, -0.68, 0.4).normalize()
                                         .multiplyScalar(distance));
    camera.near = distance / 200;
    camera.far = distance * 20;
    camera.updateProjectionMatrix();
    controls.update();
  }

  // The box of the link origins and tools of `frames` (every one, or a sample of many).
  function framesBox(frames) {
    const box = new THREE.Box3();
    const step = Math.max(1, Math.floor(frames.length / 200));
    for (let i = 0; i < frames.length; i += step) {
      const f = frames[i];
      for (const p of f.link_poses || []) {
        if (p && isFinite(p[0])) box.expandByPoint(new THREE.Vector3(p[0], p[1], p[2]));
      }
      if (f.tool && isFinite(f.tool[0])) box.expandByPoint(new THREE.Vector3().fromArray(f.tool));
    }
    return box;
  }

  function showScene(m) {
    sceneMessage = m;
    disposeTree(robot);
    robot.remove(...robot.children);
    linkGroups = (m.links || []).map((link) => {
      const group = new THREE.Group();
      group.name = link.name;
      for (const v of link.visuals || []) {
        const mesh = makeVisual(v);
        if (mesh) group.add(mesh);
      }
      group.add(new THREE.Mesh(jointGeometry, jointMaterial));
      robot.add(group);
      return group;
    });
    skeletonPositions = new Float32Array(3 * (linkGroups.length + 1));
    setAttribute(skeletonGeometry, 'position', new THREE.BufferAttribute(skeletonPositions, 3));
    skeletonGeometry.setDrawRange(0, 0);
    trailCount = 0;
    trailGeometry.setDrawRange(0, 0);
    cameraFitted = false;
    fitCamera(new THREE.Box3());
    statusEl.textContent = (m.warnings && m.warnings.length)
        ? 'warnings: ' + m.warnings.join('; ') : '';
  }

  function showCloud(m) {
    if (m === shownCloud) return;
    shownCloud = m;
    if (cloud) {
      world.remove(cloud);
      cloud.geometry.dispose();
    }
    const geometry = new THREE.BufferGeometry();
    setAttribute(geometry, 'position', new THREE.BufferAttribute(new Float32Array(m.points), 3));
    cloud = new THREE.Points(geometry, new THREE.PointsMaterial({color: 0x9fd0ff, size: 0.004}));
    cloud.frustumCulled = false;
    world.add(cloud);
  }

  function showSurface(m) {
    if (m === shownSurface) return;
    shownSurface = m;
    if (surface) {
      world.remove(surface);
      surface.geometry.dispose();
      surface = null;
    }
    if (!m || !m.vertices || m.vertices.length === 0) return;
    const geometry = new THREE.BufferGeometry();
    setAttribute(geometry, 'position',
                 new THREE.BufferAttribute(new Float32Array(m.vertices), 3));
    geometry.setIndex(m.indices);
    geometry.computeVertexNormals();
    surface = new THREE.Mesh(geometry, surfaceMaterial);
    surface.renderOrder = 1;
    surface.frustumCulled = false;
    world.add(surface);
  }

  function setTrail(points) {  // points: [[x,y,z]...], oldest first
    const n = Math.min(points.length, TRAIL_POINTS);
    const first = points.length - n;
    for (let i = 0; i < n; ++i) {
      trailPositions.set(points[first + i], 3 * i);
    }
    trailCount = n;
    trailGeometry.attributes.position.needsUpdate = true;
    trailGeometry.setDrawRange(0, n);
  }

  function appendTrail(p) {
    if (trailCount === TRAIL_POINTS) {
      trailPositions.copyWithin(0, 3, 3 * TRAIL_POINTS);
      trailCount -= 1;
    }
    trailPositions.set(p, 3 * trailCount);
    trailCount += 1;
    trailGeometry.attributes.position.needsUpdate = true;
    trailGeometry.setDrawRange(0, trailCount);
  }

  function fmt(x, digits) {
    return (x === null || x === undefined || !isFinite(x)) ? '—' : Number(x).toFixed(digits);
  }

  // The clearance (metres in the messages) as shown: millimetres to 0.1 mm, or '—' without one.
  function fmtClearance(c) {
    return (c === null || c === undefined || !isFinite(c)) ? '—' : fmt(1000 * c, 1) + ' mm';
  }

  function showFrame(m, index) {
    shownFrame = m;
    shownFrameIndex = index;
    const poses = m.link_poses || [];
    const joints = [];
    for (let i = 0; i < linkGroups.length && i < poses.length; ++i) {
      const p = poses[i];
      linkGroups[i].position.set(p[0], p[1], p[2]);
      linkGroups[i].quaternion.set(p[4], p[5], p[6], p[3]);  // message: w, x, y, z
      joints.push(new THREE.Vector3(p[0], p[1], p[2]));
    }
    if (m.tool) {
      tool.position.set(m.tool[0], m.tool[1], m.tool[2]);
      tool.visible = true;
      joints.push(tool.position.clone());
    }
    if (3 * joints.length <= skeletonPositions.length) {
      joints.forEach((p, i) => skeletonPositions.set([p.x, p.y, p.z], 3 * i));
      skeletonGeometry.attributes.position.needsUpdate = true;
      skeletonGeometry.setDrawRange(0, joints.length);
    }
    const f = new THREE.Vector3().fromArray(m.force || [0, 0, 0]);
    const magnitude = f.length();
    if (magnitude > 1e-6 && m.tool) {
      forceArrow.position.copy(tool.position);
      forceArrow.setDirection(f.clone().divideScalar(magnitude));
      const length = Math.min(0.4, Math.max(0.03, FORCE_SCALE * magnitude));
      forceArrow.setLength(length, Math.min(0.04, 0.3 * length), Math.min(0.025, 0.18 * length));
      forceArrow.visible = true;
    } else {
      forceArrow.visible = false;
    }
    surfaceMaterial.color.setHex(m.engaged ? ENGAGED_COLOR : FREE_COLOR);
    readoutEl.hidden = false;
    timeModeEl.textContent = 't ' + fmt(m.t, 3) + ' s   ' + (m.engaged ? 'ENGAGED' : 'free');
    levelSetEl.textContent = fmt(m.level_set, 4);
    clearanceEl.textContent = fmtClearance(m.clearance);
    countsEl.textContent =
        '|force| ' + fmt(magnitude, 2) + ' N' +
        '   points ' + (shownCloud ? shownCloud.points.length / 3 : 0) +
        '   triangles ' + (shownSurface && shownSurface.indices ? shownSurface.indices.length / 3 : 0) +
        (m.dropped ? '   dropped ' + m.dropped : '');
  }

  // ---- the level-set / clearance plot ---------------------------------------------------------
  // The level set on the left axis, the clearance in millimetres on its own right axis, each
  // with its current value (the shown frame's) in the legend.
  const plot = el('dac-plot');
  const plotContext = plot.getContext('2d');
  const history = [];  // [t, level_set, clearance (m) | null]
  let plotAxes = null;  // {level_set: [lo, hi], clearance_mm: [lo, hi] | null}, as last drawn

  // [lo, hi] of the finite values, padded by 5 % and at least `span` wide; null if none.
  function axisRange(values, span) {
    let lo = Infinity, hi = -Infinity;
    for (const v of values) {
      if (v !== null && isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    }
    if (lo > hi) return null;
    const pad = Math.max(0.05 * (hi - lo), 0.5 * Math.max(0, span - (hi - lo)));
    return [lo - pad, hi + pad];
  }

  function drawPlot(tNow, upTo) {
    const w = plot.width, h = plot.height, left = 30, right = 46, top = 20, bottom = 14;
    const g = plotContext;
    g.clearRect(0, 0, w, h);
    const tFirst = history.length ? history[0][0] : 0;
    const t1 = Math.max(tNow, tFirst + PLOT_WINDOW), t0 = t1 - PLOT_WINDOW;
    const visible = [];
    for (let i = 0; i < upTo; ++i) {
      const r = history[i];
      if (r[0] >= t0 && r[0] <= t1) visible.push(r);
    }
    const current = upTo > 0 ? history[upTo - 1] : null;
    const levelRange = axisRange(visible.map((r) => r[1]).concat([-0.1, 0.1]), 0);
    const clearanceRange =
        axisRange(visible.map((r) => (r[2] === null ? null : 1000 * r[2])), 1.0);
    plotAxes = {level_set: levelRange, clearance_mm: clearanceRange};
    const x = (t) => left + (w - left - right) * (t - t0) / (t1 - t0);
    const yOf = (range) => (v) => h - bottom - (h - top - bottom) * (v - range[0]) /
                                               (range[1] - range[0]);
    const yLevel = yOf(levelRange);
    g.strokeStyle = '#555'; g.lineWidth = 1;
    g.beginPath(); g.moveTo(left, yLevel(0)); g.lineTo(w - right, yLevel(0)); g.stroke();
    g.font = '10px sans-serif';
    g.fillStyle = '#bbb';
    g.textAlign = 'left';
    g.fillText(t0.toFixed(1) + ' s', left, h - 2);
    g.textAlign = 'right';
    g.fillText(t1.toFixed(1) + ' s', w - right, h - 2);
    const series = [
      {k: 1, colour: '#6fb0ff', y: yLevel, scale: 1, range: levelRange, side: 'left',
       legend: 'level set ' + (current ? fmt(current[1], 3) : '—'),
       tick: (v) => v.toPrecision(2)},
      {k: 2, colour: '#ffa030', y: clearanceRange ? yOf(clearanceRange) : null, scale: 1000,
       range: clearanceRange, side: 'right',
       legend: 'clearance ' + (current ? fmtClearance(current[2]) : '—'),
       tick: (v) => v.toFixed(Math.abs(v) < 10 ? 1 : 0) + ' mm'},
    ];
    series.forEach((s, n) => {
      g.fillStyle = s.colour;
      g.textAlign = 'left';
      g.fillText(s.legend, left + 150 * n, 12);
      if (!s.range) return;
      // The axis: its top and bottom values on its side, in the series' colour.
      g.textAlign = s.side === 'left' ? 'left' : 'right';
      const tx = s.side === 'left' ? 2 : w - 2;
      g.fillText(s.tick(s.range[1]), tx, top + 4);
      g.fillText(s.tick(s.range[0]), tx, h - bottom);
      if (s.side === 'left' && s.range[0] < 0 && s.range[1] > 0) g.fillText('0', tx, yLevel(0) + 3);
      g.strokeStyle = s.colour; g.lineWidth = 1.5;
      g.beginPath();
      let pen = false;
      for (const r of visible) {
        const v = r[s.k];
        if (v === null || !isFinite(v)) { pen = false; continue; }
        const px = x(r[0]), py = s.y(s.scale * v);
        if (pen) g.lineTo(px, py); else g.moveTo(px, py);
        pen = true;
      }
      g.stroke();
    });
    g.textAlign = 'left';
  }

  // ---- test hook ------------------------------------------------------------------------------
  let reported = false;

  function nonblankPixels() {
    const gl = renderer.getContext();
    const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    const pixels = new Uint8Array(4 * w * h);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
    const bg = new THREE.Color(BACKGROUND);
    const br = Math.round(bg.r * 255), bgG = Math.round(bg.g * 255), bb = Math.round(bg.b * 255);
    let count = 0;
    for (let i = 0; i < pixels.length; i += 4) {
      if (Math.abs(pixels[i] - br) > 2 || Math.abs(pixels[i + 1] - bgG) > 2 ||
          Math.abs(pixels[i + 2] - bb) > 2) {
        ++count;
      }
    }
    return count;
  }

  // What the renderer draws for the scene with only `objects` (and the lights) shown:
  // renderer.info.render of one frame drawn by drawScene (draw calls, triangles, points, lines).
  function drawnBy(objects) {
    const saved = world.children.map((o) => o.visible);
    world.children.forEach((o, i) => {
      if (!o.isLight) o.visible = saved[i] && objects.includes(o);
    });
    drawScene();
    world.children.forEach((o, i) => { o.visible = saved[i]; });
    const r = renderer.info.render;
    return {calls: r.calls, triangles: r.triangles, points: r.points, lines: r.lines};
  }

  // Where world point p is seen: its normalised device coordinates, the drawing buffer's pixel
  // there (x right, y down, from the top left) and that pixel's colour in the last frame drawn.
  function probe(p) {
    const gl = renderer.getContext();
    const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    const ndc = new THREE.Vector3(p[0], p[1], p[2]).project(camera);
    const x = Math.floor((ndc.x + 1) / 2 * w), y = Math.floor((1 - ndc.y) / 2 * h);
    const rgb = [-1, -1, -1];
    if (x >= 0 && x < w && y >= 0 && y < h && Math.abs(ndc.z) <= 1) {
      const pixel = new Uint8Array(4);
      gl.readPixels(x, h - 1 - y, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
      rgb[0] = pixel[0]; rgb[1] = pixel[1]; rgb[2] = pixel[2];
    }
    return {point: p, ndc: [ndc.x, ndc.y], pixel: [x, y], rgb: rgb};
  }

  // ?probe_surface=N: the centroids of N triangles of the shown surface message, spread evenly
  // over its index list (triangle round(i (n - 1) / (N - 1))), probed.
  function surfaceProbes(m, count) {
    const n = m && m.indices ? m.indices.length / 3 : 0;
    const probes = [];
    for (let i = 0; i < count && n > 0; ++i) {
      const k = count > 1 ? Math.round(i * (n - 1) / (count - 1)) : 0;
      const p = [0, 0, 0];
      for (let c = 0; c < 3; ++c) {
        const v = m.indices[3 * k + c];
        for (let d = 0; d < 3; ++d) p[d] += m.vertices[3 * v + d] / 3;
      }
      probes.push(Object.assign({triangle: k}, probe(p)));
    }
    return probes;
  }
  const surfaceProbeCount = Math.max(0, parseInt(params.get('probe_surface'), 10) || 0);

  function maybeReport() {
    if (!testMode || reported) return;
    if (!sceneMessage || !shownCloud || !shownSurface || !shownFrame) return;
    if (shownFrameIndex !== testFrame) return;
    reported = true;
    // What the renderer drew: each kind of object alone, then the whole scene (drawn last, so
    // that the probes and the pixel count read the frame the page shows).
    const drawn = {
      helpers: drawnBy([grid, axes]),
      robot: drawnBy([robot, skeleton]),
      surface: drawnBy(surface ? [surface] : []),
      points: drawnBy(cloud ? [cloud] : []),
      tool: drawnBy([tool]),
      force: drawnBy([forceArrow]),
      trail: drawnBy([trail]),
    };
    drawn.scene = drawnBy(world.children);
    const gl = renderer.getContext();
    const report = {
      type: 'test_report',
      links: linkGroups.length,
      points: shownCloud.points.length / 3,
      surface_triangles: shownSurface.indices ? shownSurface.indices.length / 3 : 0,
      cloud_t: shownCloud.t,
      surface_t: shownSurface.t,
      tool: [tool.position.x, tool.position.y, tool.position.z],
      frame: shownFrameIndex,
      t: shownFrame.t,
      drawn: drawn,
      view: {width: gl.drawingBufferWidth, height: gl.drawingBufferHeight, aspect: camera.aspect,
             fov: camera.fov},
      tool_probe: probe([tool.position.x, tool.position.y, tool.position.z]),
      surface_probes: surfaceProbes(shownSurface, surfaceProbeCount),
      level_set_text: levelSetEl.textContent,
      clearance_text: clearanceEl.textContent,
      plot: plotAxes,
      nonblank_pixels: nonblankPixels(),
    };
    window.dacTestReport = report;
    const text = JSON.stringify(report);
    if (replayMode) {
      const pre = el('dac-test-report');
      pre.textContent = text;
      pre.hidden = false;
    } else {
      fetch('/message', {method: 'POST', headers: {'Content-Type': 'application/json'},
                         body: text}).catch(() => {});
    }
  }

  // ---- the replay's data ---------------------------------------------------------------------
  function base64Bytes(text) {
    const s = atob(text.trim());
    const bytes = new Uint8Array(s.length);
    for (let i = 0; i < s.length; ++i) bytes[i] = s.charCodeAt(i);
    return bytes;
  }

  function inflate(bytes) {  // zlib (RFC 1950), by the browser
    const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('deflate'));
    return new Response(stream).arrayBuffer().then((b) => new Uint8Array(b));
  }

  // Array k of the header: its integers q (delta-coded over its stride from its origin,
  // zigzagged, in `width` byte planes at byte `at` of the payload), as Numbers (exact: |q| < 2^52).
  function decodeIntegers(header, payload, k) {
    const a = header.arrays[k];
    if (!a) throw new Error('replay: no array ' + k);
    const stride = a[1], count = a[2], origin = a[3], width = a[4], at = a[5];
    if (!(width === 1 || width === 2 || width === 4) || at + width * count > payload.length) {
      throw new Error('replay: array ' + k + ' is not in the payload');
    }
    const q = new Array(count);
    for (let i = 0; i < count; ++i) {
      let z = payload[at + i];
      if (width > 1) z += 256 * payload[at + count + i];
      if (width > 2) z += 65536 * payload[at + 2 * count + i] + 16777216 * payload[at + 3 * count + i];
      const d = z % 2 === 1 ? -(z + 1) / 2 : z / 2;
      q[i] = d + (i < stride ? origin : q[i - stride]);
    }
    return q;
  }

  // The values x = q / scale (one division, as the C++ decoder does).
  function decodeValues(header, payload, k) {
    const scale = header.arrays[k][0];
    const q = decodeIntegers(header, payload, k);
    for (let i = 0; i < q.length; ++i) q[i] = q[i] / scale;
    return q;
  }

  // The header and the inflated payload as the messages a live page receives: the scene, the
  // frames, the clouds, the surfaces, the other messages (the order of the C++ DecodeReplay).
  function decodeReplay(header, payload) {
    if (header.format !== 'dac-replay' || header.version !== 2) {
      throw new Error('replay: not a dac-replay of version 2');
    }
    const values = (k) => decodeValues(header, payload, k);
    const integers = (k) => decodeIntegers(header, payload, k);
    const messages = [];
    const scene = header.scene;
    if (scene) {
      for (const link of scene.links || []) {
        for (const v of link.visuals || []) {
          if (v.shape !== 'mesh') continue;
          v.vertices = values(v.vertices.array);
          v.indices = integers(v.indices.array);
        }
      }
      messages.push(scene);
    }
    const f = header.frames, n = f.count, links = f.links;
    const t = values(f.t), positions = values(f.link_positions);
    const quaternions = values(f.link_quaternions), tool = values(f.tool);
    const force = values(f.force), levelSet = values(f.level_set);
    const clearance = values(f.clearance), engaged = integers(f.engaged);
    const hasClearance = integers(f.has_clearance), dropped = integers(f.dropped);
    if (t.length !== n || positions.length !== 3 * links * n ||
        quaternions.length !== 4 * links * n || tool.length !== 3 * n || force.length !== 3 * n ||
        levelSet.length !== n || clearance.length !== n || engaged.length !== n ||
        hasClearance.length !== n || dropped.length !== n) {
      throw new Error('replay: the frames\' columns do not hold ' + n + ' frames');
    }
    for (let k = 0; k < n; ++k) {
      const poses = [];
      for (let l = 0; l < links; ++l) {
        const p = 3 * (links * k + l), q = 4 * (links * k + l);
        poses.push([positions[p], positions[p + 1], positions[p + 2], quaternions[q],
                    quaternions[q + 1], quaternions[q + 2], quaternions[q + 3]]);
      }
      messages.push({type: 'frame', t: t[k], link_poses: poses,
                     tool: [tool[3 * k], tool[3 * k + 1], tool[3 * k + 2]],
                     force: [force[3 * k], force[3 * k + 1], force[3 * k + 2]],
                     engaged: engaged[k] !== 0, level_set: levelSet[k],
                     clearance: hasClearance[k] !== 0 ? clearance[k] : null,
                     dropped: dropped[k]});
    }
    for (const c of header.clouds) {
      messages.push({type: 'cloud', t: c.t, points: values(c.points)});
    }
    for (const s of header.surfaces) {
      messages.push({type: 'surface', t: s.t, vertices: values(s.vertices),
                     indices: integers(s.indices)});
    }
    for (const o of header.other) messages.push(o);
    return messages;
  }

  // The messages of this page's replay (a promise).
  function loadReplay() {
    statusEl.textContent = 'decoding the replay…';
    const header = JSON.parse(replayElement.textContent);
    const payloadElement = el('dac-replay-payload');
    if (!payloadElement) throw new Error('replay: no payload');
    return inflate(base64Bytes(payloadElement.textContent)).then((payload) => {
      if (payload.length !== header.payload_bytes) {
        throw new Error('replay: the payload has ' + payload.length + ' bytes, not ' +
                        header.payload_bytes);
      }
      const messages = decodeReplay(header, payload);
      messages.refused = header.refused || {count: 0, first: []};
      return messages;
    });
  }

  // ---- replay ---------------------------------------------------------------------------------
  function startReplay(messages) {
    const frames = [], clouds = [], surfaces = [];
    for (const m of messages) {
      if (m.type === 'scene') sceneMessage = m;
      else if (m.type === 'frame') frames.push(m);
      else if (m.type === 'cloud') clouds.push(m);
      else if (m.type === 'surface') surfaces.push(m);
    }
    const byTime = (a, b) => a.t - b.t;
    clouds.sort(byTime);
    surfaces.sort(byTime);
    frames.forEach((f) => history.push([f.t, f.level_set,
                                        f.clearance === undefined ? null : f.clearance]));
    if (sceneMessage) showScene(sceneMessage);
    fitCamera(framesBox(frames));
    cameraFitted = true;
    statusEl.textContent = frames.length + ' frames, ' + clouds.length + ' clouds, ' +
                           surfaces.length + ' surfaces' +
                           (messages.refused.count
                                ? '; ' + messages.refused.count + ' refused (not shown): ' +
                                      messages.refused.first.join('; ')
                                : '');

    // The last of `list` (sorted by t) at or before t, or null.
    function latestAt(list, t) {
      let lo = 0, hi = list.length;
      while (lo < hi) {
        const mid = (lo + hi) >> 1;
        if (list[mid].t <= t) lo = mid + 1; else hi = mid;
      }
      return lo > 0 ? list[lo - 1] : null;
    }

    const controlsEl = el('dac-controls');
    const playButton = el('dac-play');
    const timeline = el('dac-timeline');
    const timeEl = el('dac-time');
    const speedEl = el('dac-speed');
    controlsEl.hidden = false;
    timeline.max = String(Math.max(0, frames.length - 1));

    let index = 0, playing = false, simTime = frames.length ? frames[0].t : 0, lastWall = null;

    function show(k) {
      if (frames.length === 0) return;
      index = Math.max(0, Math.min(frames.length - 1, k));
      const f = frames[index];
      const c = latestAt(clouds, f.t);
      if (c) showCloud(c);
      showSurface(latestAt(surfaces, f.t));
      showFrame(f, index);
      const trailFrom = Math.max(0, index - TRAIL_POINTS + 1);
      setTrail(frames.slice(trailFrom, index + 1).filter((g) => g.tool).map((g) => g.tool));
      timeline.value = String(index);
      timeEl.textContent = fmt(f.t, 3) + ' s';
      drawPlot(f.t, index + 1);
    }

    playButton.addEventListener('click', () => {
      if (!playing && index >= frames.length - 1) show(0);
      playing = !playing;
      playButton.textContent = playing ? 'Pause' : 'Play';
      simTime = frames.length ? frames[index].t : 0;
      lastWall = null;
    });
    timeline.addEventListener('input', () => {
      show(parseInt(timeline.value, 10));
      simTime = frames.length ? frames[index].t : 0;
    });

    function advance(now) {
      if (playing && frames.length) {
        if (lastWall !== null) simTime += (now - lastWall) / 1000 * parseFloat(speedEl.value);
        lastWall = now;
        let k = index;
        while (k + 1 < frames.length && frames[k + 1].t <= simTime) ++k;
        if (k !== index) show(k);
        if (index >= frames.length - 1) {
          playing = false;
          playButton.textContent = 'Play';
        }
      }
    }

    show(params.has('frame') ? testFrame : 0);
    maybeReport();  // synchronously: the page is complete when it has loaded
    return advance;
  }

  // ---- live -----------------------------------------------------------------------------------
  function startLive() {
    let frameCount = 0;
    const source = new EventSource('/events');
    source.onopen = () => { if (!sceneMessage) statusEl.textContent = 'connected, waiting for the scene…'; };
    source.onerror = () => { statusEl.textContent = 'disconnected (the run may have ended)'; };
    source.onmessage = (event) => {
      let m;
      try { m = JSON.parse(event.data); } catch (e) { return; }
      if (m.type === 'scene') {
        frameCount = 0;
        history.length = 0;
        showScene(m);
        return;
      }
      if (testMode && reported) return;  // hold frame K
      // In the test, past frame K the page holds it and takes only a first cloud and surface.
      const holding = testMode && frameCount > testFrame;
      if (m.type === 'cloud') {
        if (!holding || !shownCloud) showCloud(m);
      } else if (m.type === 'surface') {
        if (!holding || !shownSurface) showSurface(m);
      } else if (m.type === 'frame') {
        if (holding) {
          maybeReport();
          return;
        }
        const index = frameCount++;
        history.push([m.t, m.level_set, m.clearance === undefined ? null : m.clearance]);
        if (history.length > 20000) history.splice(0, 10000);
        showFrame(m, index);
        if (!cameraFitted) {
          fitCamera(framesBox([m]));
          cameraFitted = true;
        }
        if (m.tool) appendTrail(m.tool);
        drawPlot(m.t, history.length);
      }
      maybeReport();
    };
    return () => {};
  }

  let advance = () => {};
  if (replayMode) {
    Promise.resolve().then(loadReplay).then((messages) => {
      if (params.get('test') === 'decode') {
        const pre = el('dac-test-report');
        pre.textContent = JSON.stringify(messages);
        pre.hidden = false;
        return;
      }
      advance = startReplay(messages);
    }).catch((e) => {
      statusEl.textContent = 'the replay cannot be shown: ' + e.message;
    });
  } else {
    advance = startLive();
  }

  window.addEventListener('resize', () => {
    camera.aspect = window.innerWidth / window.innerHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(window.innerWidth, window.innerHeight);
  });

  function animate(now) {
    advance(now);
    controls.update();
    drawScene();
    window.requestAnimationFrame(animate);
  }
  drawScene();
  window.requestAnimationFrame(animate);
})();
