/* POSE mission report: the 3D view.
 *
 * Draws a mission's data (window.POSE_VIEW3D, written by the engine as view3d_data.js; format
 * in engine/include/pose/sim/view3d_data.hpp) with three.js r111 (Debian's libjs-three, copied
 * beside the report with its OrbitControls): the occupied voxels as instanced cubes coloured by
 * height (object voxels by object), the object models' oriented boxes and labels, the driven
 * track, every executed posture as an arrow (heading and tilt; a short white line is the body's
 * up axis, so roll shows too), the semantic viewpoints (visited green, kept amber, pruned red)
 * and a time slider that replays the track, the postures, the viewpoints and C_o.
 *
 * Usage: POSEView3D.mount(container, data) -> {dispose()}. After the first frame it sets
 * window.POSE_VIEW3D_STATUS = {ready: true, voxels, track, postures, objects, viewpoints}; an
 * error goes to console.error and into the container.
 */
(function () {
  'use strict';

  const TYPES = { int32: Int32Array, uint16: Uint16Array, float32: Float32Array, float64: Float64Array };

  function base64Bytes(s) {
    const bin = atob(s);
    const out = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; ++i) out[i] = bin.charCodeAt(i);
    return out;
  }

  async function decodeBuffer(name, b) {
    if (!b) throw new Error('view3d: buffer "' + name + '" missing');
    if (b.encoding !== 'deflate-base64') throw new Error('view3d: buffer "' + name + '" has encoding ' + b.encoding);
    const T = TYPES[b.type];
    if (!T) throw new Error('view3d: buffer "' + name + '" has type ' + b.type);
    const stream = new Blob([base64Bytes(b.data)]).stream().pipeThrough(new DecompressionStream('deflate'));
    const bytes = new Uint8Array(await new Response(stream).arrayBuffer());
    const values = new T(bytes.buffer, 0, bytes.byteLength / T.BYTES_PER_ELEMENT);
    if (values.length !== b.count * b.components) {
      throw new Error('view3d: buffer "' + name + '" holds ' + values.length + ' values, expected ' + b.count * b.components);
    }
    return values;
  }

  /** Index of the last entry with times[k * stride] <= t, or -1. */
  function lastAtOrBefore(values, stride, count, t) {
    let lo = 0, hi = count - 1, found = -1;
    while (lo <= hi) {
      const mid = (lo + hi) >> 1;
      if (values[mid * stride] <= t) { found = mid; lo = mid + 1; } else { hi = mid - 1; }
    }
    return found;
  }

  function objectColour(index) {
    return new THREE.Color().setHSL(((index * 137.508) % 360) / 360, 0.95, 0.55);
  }

  const STATUS_COLOUR = { visited: 0x1db33a, kept: 0xf2a516, pruned: 0xd8261a };

  /** Body rotation R(yaw, pitch, roll) = Rz Ry Rx (DESIGN.md §3). */
  function bodyQuaternion(yaw, pitch, roll) {
    return new THREE.Quaternion().setFromEuler(new THREE.Euler(roll, pitch, yaw, 'ZYX'));
  }

  function voxelMesh(keys, colours, indices, res) {
    const n = indices.length;
    const box = new THREE.BoxBufferGeometry(res * 0.92, res * 0.92, res * 0.92);
    const geo = new THREE.InstancedBufferGeometry();
    geo.setIndex(box.index);
    geo.setAttribute('position', box.getAttribute('position'));
    geo.setAttribute('normal', box.getAttribute('normal'));
    const offsets = new Float32Array(n * 3), cols = new Float32Array(n * 3);
    for (let i = 0; i < n; ++i) {
      const k = indices[i];
      for (let a = 0; a < 3; ++a) {
        offsets[3 * i + a] = (keys[3 * k + a] + 0.5) * res;
        cols[3 * i + a] = colours[3 * k + a];
      }
    }
    geo.setAttribute('offset', new THREE.InstancedBufferAttribute(offsets, 3));
    geo.setAttribute('icolour', new THREE.InstancedBufferAttribute(cols, 3));
    geo.maxInstancedCount = n;  // r111's name
    geo.instanceCount = n;      // later releases'
    const mat = new THREE.ShaderMaterial({
      vertexShader: [
        'attribute vec3 offset;', 'attribute vec3 icolour;', 'varying vec3 vColour;',
        'void main() {',
        '  float shade = 0.55 + 0.45 * max(dot(normal, normalize(vec3(0.35, 0.25, 0.9))), 0.0);',
        '  vColour = icolour * shade;',
        '  gl_Position = projectionMatrix * modelViewMatrix * vec4(position + offset, 1.0);',
        '}'].join('\n'),
      fragmentShader: 'varying vec3 vColour;\nvoid main() { gl_FragColor = vec4(vColour, 1.0); }',
    });
    const mesh = new THREE.Mesh(geo, mat);
    mesh.frustumCulled = false;  // the base box's bounds say nothing about the instances
    return mesh;
  }

  function textSprite(text, colour) {
    const canvas = document.createElement('canvas');
    const ctx = canvas.getContext('2d');
    ctx.font = 'bold 28px sans-serif';
    canvas.width = Math.ceil(ctx.measureText(text).width) + 16;
    canvas.height = 40;
    ctx.font = 'bold 28px sans-serif';
    ctx.fillStyle = 'rgba(255,255,255,0.8)';
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    ctx.fillStyle = colour;
    ctx.fillText(text, 8, 29);
    const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: new THREE.CanvasTexture(canvas), depthTest: false }));
    sprite.scale.set(canvas.width / 40 * 0.45, 0.45, 1);
    return sprite;
  }

  function el(tag, attrs, text) {
    const e = document.createElement(tag);
    Object.assign(e, attrs || {});
    if (text !== undefined) e.textContent = text;
    return e;
  }

  /** The mission's arrays, decoded. */
  async function decodeAll(d) {
    if (d.format !== 'pose-view3d' || d.version !== 1) throw new Error('view3d: not pose-view3d version 1 data');
    const m = {
      keys: await decodeBuffer('voxels', d.buffers.voxels),
      voxelObject: await decodeBuffer('voxel_object', d.buffers.voxel_object),
      track: await decodeBuffer('track', d.buffers.track),
      series: await decodeBuffer('timeseries', d.buffers.timeseries),
    };
    m.nVox = m.keys.length / 3;
    m.nTrack = m.track.length / 6;
    m.nSeries = m.series.length / 5;
    return m;
  }

  /** A camera framing what was mapped (the voxels' extent), seen from the south-west. */
  function makeCamera(d, m, aspect, dom) {
    const [sx, sy] = d.size_m, res = d.resolution_m;
    const camera = new THREE.PerspectiveCamera(45, aspect, 0.1, 10 * Math.max(sx, sy));
    camera.up.set(0, 0, 1);  // the world frame is z up
    const lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
    for (let k = 0; k < m.nVox; ++k) {
      for (let a = 0; a < 2; ++a) {
        lo[a] = Math.min(lo[a], m.keys[3 * k + a] * res);
        hi[a] = Math.max(hi[a], (m.keys[3 * k + a] + 1) * res);
      }
    }
    if (!(hi[0] > lo[0])) { lo[0] = 0; lo[1] = 0; hi[0] = sx; hi[1] = sy; }
    const centre = new THREE.Vector3((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0);
    const extent = Math.max(hi[0] - lo[0], hi[1] - lo[1]);
    camera.position.set(centre.x - 0.45 * extent, centre.y - 0.75 * extent, 0.8 * extent);
    const controls = new THREE.OrbitControls(camera, dom);
    controls.target.copy(centre);
    controls.update();
    return { camera, controls };
  }

  /** Voxels: height colours, object voxels by object; the floor layer in its own mesh. */
  function addVoxels(scene, d, m) {
    const res = d.resolution_m, sz = d.size_m[2];
    const colours = new Float32Array(m.nVox * 3);
    const floor = [], rest = [];
    const c = new THREE.Color();
    for (let k = 0; k < m.nVox; ++k) {
      const z = (m.keys[3 * k + 2] + 0.5) * res;
      const obj = m.voxelObject[k];
      // Height: a muted blue-to-sand ramp over the first 4 m; objects: saturated hues on top.
      if (obj > 0) c.copy(objectColour(obj - 1));
      else { const h = Math.min(1, Math.max(0, z / Math.min(sz, 4))); c.setHSL(0.6 - 0.5 * h, 0.28, 0.32 + 0.4 * h); }
      colours[3 * k] = c.r; colours[3 * k + 1] = c.g; colours[3 * k + 2] = c.b;
      (z < 0.15 && obj === 0 ? floor : rest).push(k);
    }
    const floorMesh = voxelMesh(m.keys, colours, floor, res);
    const voxels = voxelMesh(m.keys, colours, rest, res);
    scene.add(floorMesh, voxels);
    return { floorMesh, voxels };
  }

  /** Object models: oriented boxes, and labels for those past a few voxels. */
  function addObjects(scene, d) {
    const group = new THREE.Group();
    d.objects.forEach((o, i) => {
      const colour = objectColour(i);
      const edges = new THREE.LineSegments(new THREE.EdgesGeometry(new THREE.BoxBufferGeometry(o.size[0], o.size[1], o.size[2])),
                                           new THREE.LineBasicMaterial({ color: colour }));
      const basis = new THREE.Matrix4().makeBasis(new THREE.Vector3(...o.axes[0]), new THREE.Vector3(...o.axes[1]),
                                                  new THREE.Vector3(...o.axes[2]));
      basis.setPosition(new THREE.Vector3(...o.center));
      edges.matrixAutoUpdate = false;
      edges.matrix.copy(basis);
      group.add(edges);
      if (o.voxels >= 20) {
        const label = textSprite(o.class + ' #' + o.id, '#' + colour.getHexString());
        label.position.set(o.center[0], o.center[1], o.center[2] + o.size[2] / 2 + 0.4);
        group.add(label);
      }
    });
    scene.add(group);
  }

  /** The driven track (drawn up to the slider's time) and the robot's body. */
  function addTrack(scene, m) {
    const positions = new Float32Array(m.nTrack * 3);
    for (let k = 0; k < m.nTrack; ++k) positions.set([m.track[6 * k + 1], m.track[6 * k + 2], 0.06], 3 * k);
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    const line = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: 0x37c8ff }));
    line.frustumCulled = false;
    const robot = new THREE.Mesh(new THREE.BoxBufferGeometry(1.1, 0.5, 0.2), new THREE.MeshBasicMaterial({ color: 0xffe14d }));
    scene.add(line, robot);
    return { geometry, robot };
  }

  /** Postures: heading and tilt (body x axis) as an arrow, the body's up axis as a line. */
  function addPostures(scene, d) {
    return d.postures.map((p) => {
      const q = bodyQuaternion(p.yaw, p.pitch, p.roll);
      const origin = new THREE.Vector3(p.x, p.y, 0.72);
      const g = new THREE.Group();
      g.add(new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0).applyQuaternion(q), origin, 1.2, 0xff3b3b, 0.35, 0.2));
      const up = new THREE.BufferGeometry().setFromPoints([origin, origin.clone().add(new THREE.Vector3(0, 0, 0.6).applyQuaternion(q))]);
      g.add(new THREE.Line(up, new THREE.LineBasicMaterial({ color: 0xffffff })));
      scene.add(g);
      return { t: p.t, g };
    });
  }

  /** Viewpoints: one mark per candidate (its verdicts over time) and per visit. */
  function addViewpoints(scene, d) {
    const marks = new Map();
    const markGeo = new THREE.CylinderBufferGeometry(0.18, 0.18, 0.1, 12).rotateX(Math.PI / 2);
    const visitGeo = new THREE.ConeBufferGeometry(0.28, 0.6, 12).rotateX(-Math.PI / 2);
    d.viewpoints.forEach((v, i) => {
      const visit = v.status === 'visited';
      const key = visit ? 'visit/' + i : 'cand/' + v.object + '/' + v.candidate;
      if (!marks.has(key)) {
        const mesh = new THREE.Mesh(visit ? visitGeo : markGeo, new THREE.MeshBasicMaterial({ color: 0xffffff }));
        mesh.position.set(v.x, v.y, visit ? 0.35 : 0.08);
        scene.add(mesh);
        marks.set(key, { mesh, entries: [] });
      }
      marks.get(key).entries.push(v);
    });
    return marks;
  }

  /** The controls under the canvas: replay, time slider, readout, layer toggles, legend. */
  function buildPanel(container, tEnd) {
    const panel = el('div', { className: 'view3d-panel' });
    panel.style.cssText = 'display:flex;gap:0.8em;align-items:center;flex-wrap:wrap;margin:0.4em 0;font-size:14px';
    const ui = {
      play: el('button', {}, '▶ replay'),
      slider: el('input', { type: 'range', min: 0, max: tEnd, step: 0.1, value: tEnd }),
      readout: el('span'),
      floor: el('input', { type: 'checkbox', checked: true }),
      voxels: el('input', { type: 'checkbox', checked: true }),
    };
    ui.slider.style.width = '40%';
    const voxLabel = el('label', {}, ' voxels');
    voxLabel.prepend(ui.voxels);
    const floorLabel = el('label', {}, ' floor');
    floorLabel.prepend(ui.floor);
    panel.append(ui.play, ui.slider, ui.readout, voxLabel, floorLabel);
    const legend = el('div', {}, 'cyan: driven track · yellow: robot · red arrows: postures (white: body up) · ' +
                      'viewpoints: green visited, amber kept, red pruned · boxes: object models · drag to orbit, wheel to zoom');
    legend.style.cssText = 'font-size:12px;color:#555';
    container.append(panel, legend);
    return ui;
  }

  /** The state at time t, interpolated on the track (yaw the shorter way round). */
  function stateAt(m, t) {
    const k = lastAtOrBefore(m.track, 6, m.nTrack, t);
    if (k < 0) return { k, x: 0, y: 0, yaw: 0, pitch: 0, roll: 0 };
    const tr = m.track, j = Math.min(k + 1, m.nTrack - 1);
    const t0 = tr[6 * k], t1 = tr[6 * j];
    const s = t1 > t0 ? Math.min(1, (t - t0) / (t1 - t0)) : 0;
    const lerp = (a) => tr[6 * k + a] + s * (tr[6 * j + a] - tr[6 * k + a]);
    const dyaw = Math.atan2(Math.sin(tr[6 * j + 3] - tr[6 * k + 3]), Math.cos(tr[6 * j + 3] - tr[6 * k + 3]));
    return { k, x: lerp(1), y: lerp(2), yaw: tr[6 * k + 3] + s * dyaw, pitch: lerp(4), roll: lerp(5) };
  }

  async function build(container, d) {
    const m = await decodeAll(d);
    const [sx, sy] = d.size_m;
    container.textContent = '';
    const canvasBox = el('div', { className: 'view3d-canvas' });
    canvasBox.style.cssText = 'position:relative;width:100%;height:560px;background:#20242a';
    container.append(canvasBox);
    const renderer = new THREE.WebGLRenderer({ antialias: true });
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(canvasBox.clientWidth, canvasBox.clientHeight);
    canvasBox.appendChild(renderer.domElement);
    const scene = new THREE.Scene();
    scene.background = new THREE.Color(0x20242a);
    const { camera, controls } = makeCamera(d, m, canvasBox.clientWidth / canvasBox.clientHeight, renderer.domElement);
    const grid = new THREE.GridHelper(Math.max(sx, sy), Math.ceil(Math.max(sx, sy)), 0x555a60, 0x383c42);
    grid.rotation.x = Math.PI / 2;
    grid.position.set(Math.max(sx, sy) / 2, Math.max(sx, sy) / 2, 0);
    scene.add(grid);
    const { floorMesh, voxels } = addVoxels(scene, d, m);
    addObjects(scene, d);
    const track = addTrack(scene, m);
    const postures = addPostures(scene, d);
    const marks = addViewpoints(scene, d);
    const tEnd = d.t_end_s;
    const ui = buildPanel(container, tEnd);

    const render = () => renderer.render(scene, camera);
    function setTime(t) {
      const st = stateAt(m, t);
      track.geometry.setDrawRange(0, Math.max(0, st.k + 1));
      track.robot.position.set(st.x, st.y, 0.52);
      track.robot.quaternion.copy(bodyQuaternion(st.yaw, st.pitch, st.roll));
      track.robot.visible = st.k >= 0;
      postures.forEach((p) => { p.g.visible = p.t <= t; });
      marks.forEach((mark) => {
        let last = null;
        for (const e of mark.entries) if (e.t <= t) last = e;
        mark.mesh.visible = last !== null;
        if (last) mark.mesh.material.color.setHex(STATUS_COLOUR[last.status]);
      });
      const i = lastAtOrBefore(m.series, 5, m.nSeries, t);
      const s = i >= 0 ? m.series.subarray(5 * i, 5 * i + 5) : [0, 0, 0, 0, 0];
      ui.readout.textContent = 't ' + t.toFixed(0) + ' s · C_o ' + (100 * s[1]).toFixed(1) + ' % · C_s ' +
                               (100 * s[2]).toFixed(1) + ' % · ' + s[3].toFixed(0) + ' m · ' + s[4] + ' postures';
      render();
    }

    let playing = false, lastFrame = 0;
    function step(now) {
      if (!playing) return;
      const dt = lastFrame ? (now - lastFrame) / 1000 : 0;
      lastFrame = now;
      const t = Math.min(tEnd, Number(ui.slider.value) + dt * Math.max(10, tEnd / 30));
      ui.slider.value = t;
      setTime(t);
      if (t >= tEnd) { playing = false; ui.play.textContent = '▶ replay'; return; }
      requestAnimationFrame(step);
    }
    ui.play.addEventListener('click', () => {
      playing = !playing;
      ui.play.textContent = playing ? '❚❚ pause' : '▶ replay';
      if (playing) {
        if (Number(ui.slider.value) >= tEnd) ui.slider.value = 0;
        lastFrame = 0;
        requestAnimationFrame(step);
      }
    });
    ui.slider.addEventListener('input', () => setTime(Number(ui.slider.value)));
    ui.floor.addEventListener('change', () => { floorMesh.visible = ui.floor.checked; render(); });
    ui.voxels.addEventListener('change', () => { voxels.visible = ui.voxels.checked; render(); });
    controls.addEventListener('change', render);
    const onResize = () => {
      renderer.setSize(canvasBox.clientWidth, canvasBox.clientHeight);
      camera.aspect = canvasBox.clientWidth / canvasBox.clientHeight;
      camera.updateProjectionMatrix();
      render();
    };
    window.addEventListener('resize', onResize);
    setTime(tEnd);
    window.POSE_VIEW3D_STATUS = {
      ready: true, scene: d.scene, method: d.method, voxels: m.nVox, track: m.nTrack, postures: d.postures.length,
      objects: d.objects.length, viewpoints: d.viewpoints.length,
    };
    return {
      dispose() {
        playing = false;
        window.removeEventListener('resize', onResize);
        controls.dispose();
        renderer.dispose();
        renderer.forceContextLoss();
        container.textContent = '';
      },
    };
  }

  /** Mounts the view; resolves to {dispose()}. Errors are shown and logged. */
  async function mount(container, data) {
    window.POSE_VIEW3D_STATUS = { ready: false };
    try {
      if (typeof THREE === 'undefined' || !THREE.OrbitControls) throw new Error('view3d: three.js did not load (js/three.min.js)');
      if (!data) throw new Error('view3d: no mission data (view3d_data.js did not load)');
      return await build(container, data);
    } catch (e) {
      console.error(String(e && e.stack ? e.stack : e));
      container.textContent = 'The 3D view could not be drawn: ' + e.message;
      window.POSE_VIEW3D_STATUS = { ready: false, error: String(e.message) };
      return { dispose() {} };
    }
  }

  window.POSEView3D = { mount };
})();
