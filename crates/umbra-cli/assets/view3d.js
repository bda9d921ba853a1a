// Umbra report: the interactive 3-D view (three.js, vendored in assets/three/).
// Reads the JSON in <script id="umbra-data">; orbit and zoom with the mouse (OrbitControls),
// the slider moves the UAVs in time, and a link is drawn from a UAV to a node while that
// link alone meets the threshold C. Node rings are green while F_j >= C (all UAVs; under the
// outage criterion, while P(F_j < C) <= eps), red otherwise. Moving nodes and moving obstacles
// are drawn where they are at the slider's time; obstacles are translucent grey solids; the
// operating area is outlined in green.
(function () {
  'use strict';
  var data = JSON.parse(document.getElementById('umbra-data').textContent);
  var host = document.getElementById('view3d');
  var slider = document.getElementById('view3d-step');
  var label = document.getElementById('view3d-time');
  var play = document.getElementById('view3d-play');
  var view = { frames: 0, step: 0, background: data.background };
  window.__umbraView = view;

  var renderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    host.textContent = 'The 3-D view needs WebGL, which this browser does not provide.';
    console.error('3-D view: ' + e);
    return;
  }
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  renderer.setSize(host.clientWidth, host.clientHeight);
  renderer.setClearColor(data.background);
  host.appendChild(renderer.domElement);

  // Scenario (x, y, z), z up  ->  three.js (x, z, -y), y up.
  function v(p) { return new THREE.Vector3(p[0], p[2], -p[1]); }
  var lo = data.bounds.min, hi = data.bounds.max;
  var span = Math.max(hi[0] - lo[0], hi[1] - lo[1], 200);
  var centre = new THREE.Vector3((lo[0] + hi[0]) / 2, 0, -(lo[1] + hi[1]) / 2);
  var scene = new THREE.Scene();
  scene.add(new THREE.AmbientLight(0xffffff, 1.6));
  var sun = new THREE.DirectionalLight(0xffffff, 1.8);
  sun.position.set(1, 2, 1);
  scene.add(sun);

  var camera = new THREE.PerspectiveCamera(45, host.clientWidth / host.clientHeight, 1, span * 50);
  camera.position.copy(centre).add(new THREE.Vector3(-0.45 * span, 0.7 * span, 0.9 * span));
  var controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre).add(new THREE.Vector3(0, data.altitude / 2, 0));
  controls.update();

  var grid = new THREE.GridHelper(span * 1.3, 26, 0x9aa4ae, 0xd2d8de);
  grid.position.copy(centre);
  scene.add(grid);

  var dot = span * 0.012;
  // A node's position at step k: its track's when it moves.
  function nodeAt(n, k) { return n.track ? n.track[k] : n.pos; }
  var nodeCones = [];
  var nodeRings = data.nodes.map(function (n) {
    var cone = new THREE.Mesh(new THREE.ConeGeometry(dot * 1.3, dot * 3.5, 16),
      new THREE.MeshLambertMaterial({ color: n.color }));
    cone.position.copy(v(n.pos)).add(new THREE.Vector3(0, dot * 1.75, 0));
    scene.add(cone);
    nodeCones.push(cone);
    var ring = new THREE.Mesh(new THREE.RingGeometry(dot * 2.2, dot * 3.0, 40),
      new THREE.MeshBasicMaterial({ color: 0x2ca02c, side: THREE.DoubleSide }));
    ring.rotation.x = -Math.PI / 2;
    ring.position.copy(v(n.pos)).add(new THREE.Vector3(0, 1, 0));
    scene.add(ring);
    if (n.track) {
      var g = new THREE.BufferGeometry().setFromPoints(n.track.map(function (p) { return v([p[0], p[1], 0.5]); }));
      var line = new THREE.Line(g, new THREE.LineDashedMaterial({ color: n.color, dashSize: 10, gapSize: 6 }));
      line.computeLineDistances();
      scene.add(line);
    }
    return ring;
  });

  // Obstacles: translucent walls between z_min and z_max (clipped to the view), outlined.
  var ceiling = Math.max(hi[2], 1) * 1.25;
  var obstacles = (data.obstacles || []).map(function (o) {
    var group = new THREE.Group();
    var z0 = Math.max(o.z[0], 0), z1 = Math.min(o.z[1], ceiling);
    var f = o.footprint, walls = [];
    for (var i = 0; i < f.length; i++) {
      var a = f[i], b = f[(i + 1) % f.length];
      var p = [v([a[0], a[1], z0]), v([b[0], b[1], z0]), v([b[0], b[1], z1]), v([a[0], a[1], z1])];
      walls.push(p[0], p[1], p[2], p[0], p[2], p[3]);
    }
    var wg = new THREE.BufferGeometry().setFromPoints(walls);
    wg.computeVertexNormals();
    group.add(new THREE.Mesh(wg, new THREE.MeshLambertMaterial({
      color: 0x707070, transparent: true, opacity: 0.35, side: THREE.DoubleSide, depthWrite: false })));
    [z0, z1].forEach(function (z) {
      var g = new THREE.BufferGeometry().setFromPoints(f.map(function (q) { return v([q[0], q[1], z]); }));
      group.add(new THREE.LineLoop(g, new THREE.LineBasicMaterial({ color: 0x505050 })));
    });
    scene.add(group);
    return { group: group, offsets: o.offsets };
  });

  // The operating area: its outline at the floor and the ceiling and its vertical edges, green.
  if (data.area) {
    var af = data.area.footprint, az = [Math.max(data.area.z[0], 0), Math.min(data.area.z[1], ceiling)];
    var areaLine = new THREE.LineBasicMaterial({ color: 0x00aa00 });
    az.forEach(function (z) {
      var g = new THREE.BufferGeometry().setFromPoints(af.map(function (q) { return v([q[0], q[1], z]); }));
      scene.add(new THREE.LineLoop(g, areaLine));
    });
    var edges = [];
    af.forEach(function (q) { edges.push(v([q[0], q[1], az[0]]), v([q[0], q[1], az[1]])); });
    scene.add(new THREE.LineSegments(new THREE.BufferGeometry().setFromPoints(edges), areaLine));
  }

  // Target circles of a transit (rrt's ingress), dashed in each UAV's colour.
  (data.targets || []).forEach(function (c) {
    var pts = [];
    for (var k = 0; k <= 90; k++) {
      var a = 2 * Math.PI * k / 90;
      pts.push(v([c.centre[0] + c.radius * Math.cos(a), c.centre[1] + c.radius * Math.sin(a), c.centre[2]]));
    }
    var g = new THREE.BufferGeometry().setFromPoints(pts);
    var line = new THREE.Line(g, new THREE.LineDashedMaterial({ color: c.color, dashSize: 8, gapSize: 6 }));
    line.computeLineDistances();
    scene.add(line);
  });
  var steps = data.steps;
  var uavs = data.uavs.map(function (u) {
    var pts = u.pos.map(v);
    var all = new THREE.BufferGeometry().setFromPoints(pts);
    scene.add(new THREE.Line(all, new THREE.LineBasicMaterial({ color: u.color, transparent: true, opacity: 0.25 })));
    var flown = new THREE.BufferGeometry().setFromPoints(pts);
    scene.add(new THREE.Line(flown, new THREE.LineBasicMaterial({ color: u.color })));
    var marker = new THREE.Mesh(new THREE.SphereGeometry(dot, 20, 14), new THREE.MeshLambertMaterial({ color: u.color }));
    scene.add(marker);
    var drop = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3()]);
    scene.add(new THREE.Line(drop, new THREE.LineBasicMaterial({ color: u.color, transparent: true, opacity: 0.5 })));
    var links = data.nodes.map(function () {
      var g = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3()]);
      var line = new THREE.Line(g, new THREE.LineBasicMaterial({ color: u.color }));
      scene.add(line);
      return line;
    });
    return { pts: pts, flown: flown, marker: marker, drop: drop, links: links };
  });

  function render() {
    renderer.render(scene, camera);
    view.frames++;
  }

  function setStep(k) {
    k = Math.max(0, Math.min(steps, k | 0));
    view.step = k;
    var m = data.nodes.length;
    uavs.forEach(function (u, i) {
      var p = u.pts[k];
      u.marker.position.copy(p);
      u.flown.setDrawRange(0, k + 1);
      u.drop.setFromPoints([p, new THREE.Vector3(p.x, 0, p.z)]);
      u.links.forEach(function (line, j) {
        var on = data.link_ok[k].charAt(i * m + j) === '1';
        line.visible = on;
        if (on) line.geometry.setFromPoints([p, v(nodeAt(data.nodes[j], k))]);
      });
    });
    data.nodes.forEach(function (n, j) {
      if (!n.track) return;
      var q = v(nodeAt(n, k));
      nodeCones[j].position.copy(q).add(new THREE.Vector3(0, dot * 1.75, 0));
      nodeRings[j].position.copy(q).add(new THREE.Vector3(0, 1, 0));
    });
    obstacles.forEach(function (o) {
      if (o.offsets) o.group.position.copy(v(o.offsets[k]));
    });
    var ok = 0;
    nodeRings.forEach(function (ring, j) {
      var good = data.node_ok[k].charAt(j) === '1';
      if (good) ok++;
      ring.material.color.set(good ? 0x2ca02c : 0xd62728);
    });
    var transit = (data.ingress_steps || []).some(function (r) { return k > r[0] && k <= r[1]; });
    label.textContent = 't = ' + (k * data.slot_s).toFixed(1) + ' s (step ' + k + ' of ' + steps + '); C = ' +
      data.threshold_db[k] + ' dB; ' + (data.criterion || 'F_j \u2265 C') + ' at ' + ok + ' of ' + m + ' nodes' +
      (transit ? '; in transit to the target formation' : '');
    if (data.geo) {
      // Where the UAVs are on the Earth (WGS84; altitude above mean sea level).
      label.textContent += data.geo.uavs.map(function (g, i) {
        var q = g[k];
        return ' \u00b7 ' + data.uavs[i].name + ' ' + Math.abs(q[0]).toFixed(6) + (q[0] >= 0 ? '\u00b0 N ' : '\u00b0 S ') +
          Math.abs(q[1]).toFixed(6) + (q[1] >= 0 ? '\u00b0 E ' : '\u00b0 W ') + q[2].toFixed(1) + ' m';
      }).join('');
    }
    if (String(slider.value) !== String(k)) slider.value = String(k);
    // Where the obstacles and nodes are drawn now (three.js coordinates), for the self-test.
    view.world = {
      obstacles: obstacles.map(function (o) { return [o.group.position.x, o.group.position.y, o.group.position.z]; }),
      nodes: nodeCones.map(function (c) { return [c.position.x, c.position.z]; })
    };
    render();
  }
  view.setStep = setStep;

  slider.max = String(steps);
  slider.addEventListener('input', function () { setStep(Number(slider.value)); });
  controls.addEventListener('change', render);
  var timer = null;
  play.addEventListener('click', function () {
    if (timer) {
      clearInterval(timer);
      timer = null;
      play.textContent = 'Play';
      return;
    }
    play.textContent = 'Pause';
    if (view.step >= steps) setStep(0);
    timer = setInterval(function () {
      if (view.step >= steps) {
        clearInterval(timer);
        timer = null;
        play.textContent = 'Play';
      } else {
        setStep(view.step + 1);
      }
    }, 80);
  });
  // A node's name on hover: the node marker nearest the pointer, within 14 px on screen.
  host.style.position = 'relative';
  var tip = document.createElement('div');
  tip.className = 'view3d-tip';
  tip.style.cssText = 'position:absolute;pointer-events:none;display:none;padding:2px 6px;' +
    'background:rgba(255,255,255,0.92);border:1px solid #9aa4ae;border-radius:3px;font:12px sans-serif;';
  host.appendChild(tip);
  // Node j's marker in the canvas's pixels, or null when it is behind the camera.
  function nodeScreen(j) {
    var p = nodeCones[j].position.clone().project(camera);
    if (p.z > 1) return null;
    var w = renderer.domElement.clientWidth, h = renderer.domElement.clientHeight;
    return [(p.x + 1) / 2 * w, (1 - p.y) / 2 * h];
  }
  view.nodeScreen = nodeScreen;
  view.nodeCount = data.nodes.length;
  renderer.domElement.addEventListener('pointermove', function (e) {
    var r = renderer.domElement.getBoundingClientRect();
    var x = e.clientX - r.left, y = e.clientY - r.top, best = -1, bestD = 14;
    data.nodes.forEach(function (n, j) {
      var q = nodeScreen(j);
      if (!q) return;
      var d = Math.hypot(q[0] - x, q[1] - y);
      if (d < bestD) { best = j; bestD = d; }
    });
    if (best < 0) {
      tip.style.display = 'none';
      return;
    }
    tip.textContent = data.nodes[best].name;
    tip.style.left = (x + 12) + 'px';
    tip.style.top = (y - 10) + 'px';
    tip.style.display = 'block';
  });
  renderer.domElement.addEventListener('pointerleave', function () { tip.style.display = 'none'; });
  window.addEventListener('resize', function () {
    camera.aspect = host.clientWidth / host.clientHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(host.clientWidth, host.clientHeight);
    render();
  });
  setStep(steps);
  requestAnimationFrame(render);
})();
