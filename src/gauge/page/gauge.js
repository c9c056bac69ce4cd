// The gauge-figure task (isoink gauge make writes it into KIT/index.html with the kit's trials).
// Trials come in an order seeded by the kit and the observer's code; each shows a stimulus with
// a gauge (a disc drawn as the ellipse it projects to, and its stick) that follows the pointer
// while it is dragged: the pointer's offset from the gauge's centre, over DRAG_RADIUS screen (CSS)
// pixels whatever the stage's scale, is the normal's image-plane part (x right, y up), its z
// toward the eye the rest of a unit vector.
// The answers (each setting and its time) are saved as JSON. The page reads nothing but the
// kit's images: it never sees the answer key.
(function () {
  "use strict";
  const kit = JSON.parse(document.getElementById("kit-data").textContent);
  const PAD = 120;          // canvas pixels around the image: room to drag beyond its edge
  const DRAG_RADIUS = 100;  // pointer offset (CSS pixels) that lays the disc edge-on
  const DISC = 16, STICK = 26;

  // Seeded order: mulberry32 from a 32-bit FNV-1a hash of the kit's seed and the observer.
  function hash32(text) {
    let h = 0x811c9dc5;
    for (let i = 0; i < text.length; ++i) {
      h ^= text.charCodeAt(i);
      h = Math.imul(h, 0x01000193) >>> 0;
    }
    return h >>> 0;
  }
  function generator(seed) {
    let a = seed >>> 0;
    return function () {
      a = (a + 0x6d2b79f5) >>> 0;
      let t = a;
      t = Math.imul(t ^ (t >>> 15), t | 1);
      t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
      return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
    };
  }
  function shuffled(list, random) {
    const out = list.slice();
    for (let i = out.length - 1; i > 0; --i) {
      const j = Math.floor(random() * (i + 1));
      [out[i], out[j]] = [out[j], out[i]];
    }
    return out;
  }

  const $ = (id) => document.getElementById(id);
  const canvas = $("stage"), ctx = canvas.getContext("2d");
  const images = {};
  let observer = "", queue = [], index = 0, normal = [0, 0, 1], dragged = false, dragging = false;
  let shownAt = 0, feedback = false, started = "";
  const answers = [];

  function image(name) {
    if (!images[name]) {
      const img = new Image();
      img.src = name;
      images[name] = img;
    }
    return images[name];
  }

  function centre(trial) {
    return [PAD + trial.pixel[0] + 0.5, PAD + trial.pixel[1] + 0.5];
  }

  function drawGauge(c, n, colour) {
    const [cx, cy] = c;
    const nz = Math.max(0, n[2]);
    const tilt = Math.atan2(-n[1], n[0]);  // on screen (y down)
    ctx.save();
    ctx.lineCap = "round";
    for (const [width, style] of [[4.5, "rgba(0,0,0,0.85)"], [2, colour]]) {
      ctx.lineWidth = width;
      ctx.strokeStyle = style;
      ctx.beginPath();
      ctx.ellipse(cx, cy, Math.max(0.5, DISC * nz), DISC, tilt, 0, 2 * Math.PI);
      ctx.stroke();
      ctx.beginPath();
      ctx.moveTo(cx, cy);
      ctx.lineTo(cx + STICK * n[0], cy - STICK * n[1]);
      ctx.stroke();
    }
    ctx.restore();
  }

  function draw() {
    const trial = queue[index];
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    const img = image(trial.image);
    if (img.complete) ctx.drawImage(img, PAD, PAD);
    else img.onload = draw;
    if (feedback) drawGauge(centre(trial), trial.normal_view, "#33dd55");
    drawGauge(centre(trial), normal, "#ffd21f");
    canvas.dataset.trial = trial.id || "";
    canvas.dataset.cx = String(centre(trial)[0]);
    canvas.dataset.cy = String(centre(trial)[1]);
    canvas.dataset.dragRadius = String(DRAG_RADIUS);  // CSS pixels
  }

  function show() {
    const trial = queue[index];
    const practice = !!trial.practice;
    const scored = queue.filter((t) => !t.practice).length;
    const done = queue.slice(0, index).filter((t) => !t.practice).length;
    $("progress").value = practice ? 0 : done / Math.max(1, scored);
    $("count").textContent = practice ? "" : `${done + 1} of ${scored}`;
    $("phase").textContent = practice ? "Practice" : "";
    $("message").textContent = "";
    // A seeded start, neither facing the eye nor edge-on, so no setting is the default.
    const r = generator(hash32(kit.seed + "|" + observer + "|start|" + index));
    const slant = 0.35 + 0.6 * r(), tilt = 2 * Math.PI * r();
    normal = [Math.sin(slant) * Math.cos(tilt), Math.sin(slant) * Math.sin(tilt), Math.cos(slant)];
    dragged = false;
    feedback = false;
    $("next").disabled = true;
    shownAt = performance.now();
    draw();
  }

  function setFromPointer(event) {
    // The gauge's centre on screen (the canvas may be scaled to fit the window).
    const rect = canvas.getBoundingClientRect();
    const [cx, cy] = centre(queue[index]);
    const sx = rect.left + cx * rect.width / canvas.width;
    const sy = rect.top + cy * rect.height / canvas.height;
    let dx = (event.clientX - sx) / DRAG_RADIUS, dy = -(event.clientY - sy) / DRAG_RADIUS;
    const len = Math.hypot(dx, dy), most = 0.999;
    if (len > most) {
      dx *= most / len;
      dy *= most / len;
    }
    normal = [dx, dy, Math.sqrt(Math.max(0, 1 - dx * dx - dy * dy))];
    dragged = true;
    $("next").disabled = false;
    draw();
  }

  canvas.addEventListener("pointerdown", (e) => {
    if (feedback) return;
    dragging = true;
    canvas.setPointerCapture(e.pointerId);
    setFromPointer(e);
  });
  canvas.addEventListener("pointermove", (e) => {
    if (dragging) setFromPointer(e);
  });
  const release = () => { dragging = false; };
  canvas.addEventListener("pointerup", release);
  canvas.addEventListener("pointercancel", release);

  function next() {
    if (!dragged) return;
    const trial = queue[index];
    if (trial.practice && !feedback) {
      feedback = true;
      $("message").textContent = "Green: how the disc lies on the surface there. Next to go on.";
      draw();
      return;
    }
    if (!trial.practice) {
      const len = Math.hypot(normal[0], normal[1], normal[2]);
      answers.push({id: trial.id, normal_view: normal.map((v) => v / len),
                    ms: Math.round(performance.now() - shownAt)});
    }
    index += 1;
    if (index < queue.length) show();
    else finish();
  }
  $("next").addEventListener("click", next);
  document.addEventListener("keydown", (e) => {
    if (e.key !== "Enter" || $("task").hidden) return;
    e.preventDefault();  // not also a click of the focused Next button: one step per key
    next();
  });

  function result() {
    return {observer: observer, kit: kit.kit, started: started,
            finished: new Date().toISOString(), answers: answers};
  }

  function finish() {
    $("task").hidden = true;
    $("done").hidden = false;
    $("summary").textContent = `${answers.length} settings recorded for observer ${observer}.`;
    $("answers").value = JSON.stringify(result());
  }

  $("save").addEventListener("click", () => {
    const blob = new Blob([JSON.stringify(result(), null, 1)], {type: "application/json"});
    const a = document.createElement("a");
    a.href = URL.createObjectURL(blob);
    a.download = `answers-${observer.replace(/[^A-Za-z0-9_.-]/g, "_")}.json`;
    document.body.appendChild(a);
    a.click();
    a.remove();
  });

  $("practice-count").textContent = String(kit.practice.length);
  $("observer").addEventListener("input", () => {
    $("start").disabled = $("observer").value.trim() === "";
  });
  $("start").addEventListener("click", () => {
    observer = $("observer").value.trim();
    started = new Date().toISOString();
    const random = generator(hash32(kit.seed + "|" + observer));
    queue = kit.practice.map((p) => Object.assign({practice: true}, p))
        .concat(shuffled(kit.trials, random));
    canvas.width = kit.image_size[0] + 2 * PAD;
    canvas.height = kit.image_size[1] + 2 * PAD;
    for (const t of queue) image(t.image);  // load them all now: no wait between trials
    $("intro").hidden = true;
    $("task").hidden = false;
    index = 0;
    show();
  });
})();
