// The FAME design gallery: filters, picks, and the 3D view. Data: #fame-data (written by
// `fame gallery`). No network access: the viewer is vendor/model-viewer-umd.min.js.
(function () {
  "use strict";
  const data = JSON.parse(document.getElementById("fame-data").textContent);
  const PREVIEW = 24; // cards shown per generation before "Show all"
  const fromDisk = location.protocol === "file:";
  const state = {
    sort: "rank",
    category: "",
    // The 3D view of an offspring colours its parts by the parent they came from.
    byParent: true,
    minScore: 0,
    labels: new Set(),
    expanded: new Set(),
    picks: { generation: null, ranks: new Set() },
    // Labels the next generation must carry: the run's, until the user changes them.
    requires: new Set((data.config && data.config.user_labels) || []),
    open: null, // [generation, rank]
    fresh: null, // the generation "Evolve" just made
    showRejected: false, // list the newest generation's rejected offspring
  };
  const $ = (id) => document.getElementById(id);
  const generations = data.generations.slice().reverse(); // newest first
  const byName = new Map();
  for (const g of data.generations) {
    for (const c of g.cards) byName.set(c.name, { g: g.index, rank: c.rank });
  }

  function el(tag, cls, text) {
    const e = document.createElement(tag);
    if (cls) e.className = cls;
    if (text !== undefined && text !== null) e.textContent = text;
    return e;
  }
  // Two decimals, three near the top of the scale, where the best offspring crowd (0.996 and
  // 0.999 would both read 1.00).
  function fmt(x) {
    if (typeof x !== "number") return "–";
    return x.toFixed(x >= 0.95 && x < 1 ? 3 : 2);
  }
  function toast(message, error) {
    const t = $("toast");
    t.textContent = message;
    t.className = "toast" + (error ? " error" : "");
    t.hidden = false;
    clearTimeout(toast.timer);
    toast.timer = setTimeout(() => (t.hidden = true), error ? 6000 : 3000);
  }
  function chip(label) {
    const c = el("span", "chip");
    const dot = el("i");
    dot.style.background = data.palette[label] || data.unlabelled;
    c.append(dot, document.createTextNode(label));
    return c;
  }
  function card(g, rank) {
    return data.generations[g] && data.generations[g].cards[rank];
  }

  // ---- header and filters -------------------------------------------------------------
  const offspringCount = data.generations.reduce((n, g) => n + (g.index ? g.cards.length : 0), 0);
  const cfg = data.config || {};
  const summary = [
    `${data.generations.length - 1} of ${cfg.generations ?? "?"} generations`,
    `${offspringCount} offspring`,
    `ranked by ${String(cfg.ranking || "plausibility").replace("-", " ")}`,
    cfg.user_labels && cfg.user_labels.length ? `next generation requires: ${cfg.user_labels.join(", ")}` : null,
    `seed ${cfg.seed ?? "?"}`,
  ].filter(Boolean);
  $("run-summary").textContent = summary.join(" · ");

  let maxScore = 0;
  const categories = new Set();
  for (const g of data.generations) {
    for (const c of g.cards) {
      if (typeof c.plausibility === "number") maxScore = Math.max(maxScore, c.plausibility);
      for (const [name] of c.categories || []) categories.add(name);
    }
  }
  const slider = $("min-score");
  slider.max = String(Math.max(0.01, Math.ceil(maxScore * 100) / 100));
  slider.step = String(Number(slider.max) / 100);
  slider.addEventListener("input", () => {
    state.minScore = Number(slider.value);
    $("min-score-value").textContent = state.minScore.toFixed(2);
    renderAll();
  });
  for (const name of [...categories].sort()) {
    const o = el("option", null, name);
    o.value = name;
    $("category").append(o);
  }
  const categorySort = document.querySelector('#sort option[value="category"]');
  $("category").addEventListener("change", (e) => {
    state.category = e.target.value;
    categorySort.disabled = !state.category;
    categorySort.textContent = state.category ? `Score as ${state.category}` : "Score in the category";
    if (!state.category && state.sort === "category") {
      state.sort = "rank";
      $("sort").value = "rank";
    }
    renderAll();
  });
  $("sort").addEventListener("change", (e) => {
    state.sort = e.target.value;
    renderAll();
  });
  for (const label of Object.keys(data.palette)) {
    const c = chip(label);
    c.title = `Only shapes with a ${label} part`;
    c.tabIndex = 0;
    const toggle = () => {
      state.labels.has(label) ? state.labels.delete(label) : state.labels.add(label);
      c.classList.toggle("on", state.labels.has(label));
      renderAll();
    };
    c.addEventListener("click", toggle);
    c.addEventListener("keydown", (e) => (e.key === "Enter" || e.key === " ") && (e.preventDefault(), toggle()));
    $("label-filter").append(c);
  }

  function passes(c) {
    if (state.minScore > 0 && !(typeof c.plausibility === "number" && c.plausibility >= state.minScore)) {
      return false;
    }
    if (state.category) {
      // Serves the category: its best one, a declared one, or above the multi-functionality threshold.
      const cats = c.categories || [];
      const top = cats[0];
      const hit = cats.find(([n]) => n === state.category);
      const serves = (top && top[0] === state.category) ||
        (hit && (hit[1] === null || (typeof hit[1] === "number" && hit[1] > 0.9)));
      if (!serves) return false;
    }
    for (const l of state.labels) if (!(c.labels || []).includes(l)) return false;
    return true;
  }
  function categoryScore(c, name) {
    const hit = (c.categories || []).find(([n]) => n === name);
    return hit && typeof hit[1] === "number" ? hit[1] : -Infinity;
  }
  function sorted(cards) {
    const key = state.sort;
    if (key === "rank") return cards;
    if (key === "category") {
      return cards.slice().sort((a, b) =>
        categoryScore(b, state.category) - categoryScore(a, state.category) || a.rank - b.rank);
    }
    return cards.slice().sort((a, b) => {
      const x = typeof a[key] === "number" ? a[key] : -Infinity;
      const y = typeof b[key] === "number" ? b[key] : -Infinity;
      return y - x || a.rank - b.rank;
    });
  }

  // ---- cards ------------------------------------------------------------------------
  function parentLink(name) {
    const where = byName.get(name);
    if (!where) return el("span", null, name);
    const a = el("a", null, name);
    a.href = "#";
    a.title = `Show ${name} (generation ${where.g})`;
    a.addEventListener("click", (e) => {
      e.preventDefault();
      e.stopPropagation();
      reveal(where.g, where.rank);
    });
    return a;
  }
  // A parent's small thumbnail (click: show its card), with its role in the crossover.
  function parentThumb(name, role) {
    const where = byName.get(name);
    const p = where && card(where.g, where.rank);
    const a = el("a", `parent-thumb ${role}`);
    a.href = "#";
    a.title = `${role === "donor" ? "Donor" : "Receiver"}: ${name}${where ? ` (generation ${where.g})` : ""}`;
    if (p && p.thumb) {
      const img = el("img");
      img.src = p.thumb;
      img.alt = name;
      img.loading = "lazy";
      img.width = 44;
      img.height = 44;
      a.append(img);
    } else {
      a.append(el("span", null, name));
    }
    a.addEventListener("click", (e) => {
      e.preventDefault();
      e.stopPropagation();
      if (where) reveal(where.g, where.rank);
    });
    return a;
  }
  // The family tree of a shape back to the initial population: each offspring with its
  // receiving parent and its donor, as nested lists.
  function familyTree(name, depth) {
    const where = byName.get(name);
    const c = where && card(where.g, where.rank);
    const li = el("li");
    const head = el("div", "tree-node");
    if (c && c.thumb) {
      const img = el("img");
      img.src = c.thumb;
      img.alt = name;
      img.loading = "lazy";
      img.width = 40;
      img.height = 40;
      head.append(img);
    }
    const label = el("div");
    label.append(parentLink(name));
    if (c && c.operation) {
      label.append(el("div", "muted", `${c.operation.replace(/-/g, " ")}; in: ${(c.incoming || []).join(", ") || "nothing"}`));
    } else {
      label.append(el("div", "muted", where ? "initial population" : "not in this gallery"));
    }
    head.append(label);
    li.append(head);
    if (c && c.operation && depth < 12) {
      const ul = el("ul", "tree");
      const r = familyTree(c.target, depth + 1);
      r.querySelector(".tree-node").prepend(el("span", "role receiver", "receiver"));
      const d = familyTree(c.donor, depth + 1);
      d.querySelector(".tree-node").prepend(el("span", "role donor", "donor"));
      ul.append(r, d);
      for (const step of c.further || []) {
        const f = familyTree(step.donor, depth + 1);
        f.querySelector(".tree-node").prepend(el("span", "role donor", "further donor"));
        ul.append(f);
      }
      li.append(ul);
    }
    return li;
  }
  // A GLB's JSON and binary chunks, and the GLB made back from them.
  function parseGlb(buffer) {
    const view = new DataView(buffer);
    if (view.getUint32(0, true) !== 0x46546c67) throw new Error("not a GLB");
    const jsonLength = view.getUint32(12, true);
    const gltf = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 20, jsonLength)));
    const at = 20 + jsonLength;
    const bin = buffer.byteLength >= at + 8
      ? new Uint8Array(buffer, at + 8, view.getUint32(at, true))
      : new Uint8Array(0);
    return { gltf, bin };
  }
  function packGlb(gltf, bin) {
    const text = new TextEncoder().encode(JSON.stringify(gltf));
    const padded = Math.ceil(text.length / 4) * 4;
    const binPadded = Math.ceil(bin.length / 4) * 4;
    const out = new Uint8Array(20 + padded + (bin.length ? 8 + binPadded : 0));
    const o = new DataView(out.buffer);
    o.setUint32(0, 0x46546c67, true);
    o.setUint32(4, 2, true);
    o.setUint32(8, out.length, true);
    o.setUint32(12, padded, true);
    o.setUint32(16, 0x4e4f534a, true);
    out.set(text, 20);
    out.fill(0x20, 20 + text.length, 20 + padded);
    if (bin.length) {
      o.setUint32(20 + padded, binPadded, true);
      o.setUint32(24 + padded, 0x004e4942, true);
      out.set(bin, 28 + padded);
    }
    return URL.createObjectURL(new Blob([out], { type: "model/gltf-binary" }));
  }
  // Every part coloured by the parent it came from: the receiver's parts slate, the
  // incoming (donor's) parts orange. Parts are the nodes with `extras.fame.id`.
  function colourByParent(gltf, incoming) {
    gltf.materials = gltf.materials || [];
    const base = gltf.materials.length;
    const pbr = (rgb) => ({ baseColorFactor: [...rgb, 1], metallicFactor: 0, roughnessFactor: 0.75 });
    gltf.materials.push({ name: "fame:receiver", pbrMetallicRoughness: pbr([0.45, 0.52, 0.62]) });
    gltf.materials.push({ name: "fame:donor", pbrMetallicRoughness: pbr([0.93, 0.5, 0.18]) });
    const ids = new Set(incoming);
    for (const node of gltf.nodes || []) {
      const fame = node.extras && node.extras.fame;
      if (!fame || node.mesh === undefined) continue;
      for (const p of gltf.meshes[node.mesh].primitives) p.material = ids.has(fame.id) ? base + 1 : base;
    }
  }
  // The functional spaces drawn as translucent boxes, green when free and red when blocked:
  // each box `[min x, y, z, max x, y, z, blocked share, blocked]` in the shape's frame, a
  // child of the root node (which turns the shape's +Z up to glTF's +Y). Returns the new
  // binary chunk.
  function addSpaceBoxes(gltf, bin, spaces) {
    const boxes = spaces.flatMap((s) => s.boxes.map((b) => [s, b]));
    if (!boxes.length) return bin;
    const start = Math.ceil(bin.length / 4) * 4;
    const out = new Uint8Array(start + boxes.length * (96 + 72));
    out.set(bin, 0);
    gltf.buffers = gltf.buffers || [{}];
    gltf.buffers[0].byteLength = out.length;
    gltf.bufferViews = gltf.bufferViews || [];
    gltf.accessors = gltf.accessors || [];
    gltf.meshes = gltf.meshes || [];
    gltf.nodes = gltf.nodes || [];
    gltf.materials = gltf.materials || [];
    const material = (name, rgba) => {
      gltf.materials.push({ name, alphaMode: "BLEND", doubleSided: true,
        pbrMetallicRoughness: { baseColorFactor: rgba, metallicFactor: 0, roughnessFactor: 1 } });
      return gltf.materials.length - 1;
    };
    const free = material("fame:space-free", [0.15, 0.8, 0.3, 0.3]);
    const blocked = material("fame:space-blocked", [0.9, 0.15, 0.12, 0.45]);
    const root = gltf.nodes[(gltf.scenes && gltf.scenes[0] && gltf.scenes[0].nodes[0]) || 0];
    root.children = root.children || [];
    // Corner k has x from bit 0, y from bit 1 and z from bit 2; two triangles a face.
    const faces = [0, 1, 3, 0, 3, 2, 4, 6, 7, 4, 7, 5, 0, 4, 5, 0, 5, 1,
      2, 3, 7, 2, 7, 6, 0, 2, 6, 0, 6, 4, 1, 5, 7, 1, 7, 3];
    boxes.forEach(([s, b], k) => {
      const at = start + k * 168;
      const v = new Float32Array(out.buffer, at, 24);
      for (let c = 0; c < 8; c++) {
        v[3 * c] = c & 1 ? b[3] : b[0];
        v[3 * c + 1] = c & 2 ? b[4] : b[1];
        v[3 * c + 2] = c & 4 ? b[5] : b[2];
      }
      new Uint16Array(out.buffer, at + 96, 36).set(faces);
      gltf.bufferViews.push({ buffer: 0, byteOffset: at, byteLength: 96, target: 34962 });
      gltf.bufferViews.push({ buffer: 0, byteOffset: at + 96, byteLength: 72, target: 34963 });
      const views = gltf.bufferViews.length;
      gltf.accessors.push({ bufferView: views - 2, componentType: 5126, count: 8, type: "VEC3",
        min: [b[0], b[1], b[2]], max: [b[3], b[4], b[5]] });
      gltf.accessors.push({ bufferView: views - 1, componentType: 5123, count: 36, type: "SCALAR" });
      const accessors = gltf.accessors.length;
      gltf.meshes.push({ name: `space: ${s.label}`, primitives: [{ attributes: { POSITION: accessors - 2 },
        indices: accessors - 1, mode: 4, material: b[7] ? blocked : free }] });
      gltf.nodes.push({ name: `space: ${s.label} of ${s.parts.join(", ")}`, mesh: gltf.meshes.length - 1 });
      root.children.push(gltf.nodes.length - 1);
    });
    return out;
  }
  function cardElement(g, c) {
    const node = el("article", "card");
    node.dataset.generation = g;
    node.dataset.rank = c.rank;
    node.id = `card-${g}-${c.rank}`;
    const picked = state.picks.generation === g && state.picks.ranks.has(c.rank);
    if (picked) node.classList.add("picked");
    if (state.open && state.open[0] === g && state.open[1] === c.rank) node.classList.add("open");

    const thumb = el("div", "thumb");
    const img = el("img");
    img.src = c.thumb;
    img.alt = c.name;
    img.loading = "lazy";
    img.width = 256;
    img.height = 256;
    thumb.append(img);
    thumb.append(el("span", "rank", g === 0 ? "parent" : `#${c.rank + 1}`));
    if (c.parent_next) {
      const last = g === data.generations.length - 1;
      const b = el("span", "next-badge", last ? "suggested parent" : `parent of gen ${g + 1}`);
      b.title = last
        ? "The run's automatic parent selection would pick this shape"
        : `A parent of generation ${g + 1}`;
      thumb.append(b);
    }
    const pick = el("label", "pick");
    const box = el("input");
    box.type = "checkbox";
    box.checked = picked;
    box.setAttribute("aria-label", `Pick ${c.name}`);
    box.addEventListener("click", (e) => e.stopPropagation());
    box.addEventListener("change", () => togglePick(g, c.rank, box.checked));
    pick.addEventListener("click", (e) => e.stopPropagation());
    pick.append(box, document.createTextNode(picked ? "Picked" : "Pick"));
    thumb.append(pick);
    node.append(thumb);

    const body = el("div", "body");
    body.append(el("div", "name", c.name));
    if (typeof c.plausibility === "number") {
      const scores = el("div", "scores");
      const bar = el("div", "bar");
      const fill = el("span");
      fill.style.width = `${Math.min(100, (100 * c.plausibility) / Math.max(maxScore, 1e-9)).toFixed(1)}%`;
      bar.append(fill);
      const why = typeof c.paper_plausibility === "number"
        ? `Plausibility: the probability that a person would keep it (the paper's best-subset score: ${fmt(c.paper_plausibility)})`
        : "Plausibility";
      bar.title = why;
      const s = el("span", "score", fmt(c.plausibility));
      s.title = why;
      const mf = el("span", "mf", `${c.multi_functionality} fn`);
      mf.title = "Multi-functionality: the functions whose parts work in place";
      scores.append(bar, s, mf);
      body.append(scores);
    }
    if (c.explanation) {
      const failed = c.explanation.tests.filter(([, ok]) => !ok).map(([t]) => t);
      const line = el("div", failed.length ? "inplace fails" : "inplace ok",
        failed.length ? `✗ ${failed.join(", ")}` : `✓ ${c.explanation.tests.length} tests in place`);
      line.title = failed.length
        ? (c.explanation.findings || []).join("\n")
        : "Every part can do its job where it sits: " + c.explanation.tests.map(([t]) => t).join(", ");
      body.append(line);
    }
    const cats = el("div", "cats");
    const top = (c.categories || []).slice(0, 3);
    if (top.length) {
      top.forEach(([name, score], i) => {
        if (i) cats.append(document.createTextNode(" · "));
        const b = el("b", null, name);
        cats.append(b);
        if (typeof score === "number") cats.append(document.createTextNode(` ${fmt(score)}`));
      });
      cats.title = (c.categories || []).map(([n, s]) => `${n} ${fmt(s)}`).join("\n");
    } else {
      cats.textContent = "no category";
    }
    body.append(cats);
    const chips = el("div", "chips");
    for (const l of c.labels || []) chips.append(chip(l));
    body.append(chips);
    const lineage = el("div", "lineage");
    if (c.operation) {
      const parents = el("div", "parents");
      parents.append(parentThumb(c.target, "receiver"), el("span", "arrow", "←"), parentThumb(c.donor, "donor"));
      const took = el("span", "took", (c.incoming || []).join(", ") || "nothing");
      took.title = "The part group that came in from the donor";
      parents.append(took);
      lineage.append(parents);
      lineage.append(el("span", `op ${c.operation}`, c.operation.replace(/-/g, " ")), document.createTextNode(" "));
      lineage.append(parentLink(c.target), document.createTextNode(" ← "), parentLink(c.donor));
    } else {
      lineage.append(el("span", "op initial", "initial population"));
    }
    body.append(lineage);
    node.append(body);
    node.tabIndex = 0;
    node.setAttribute("aria-label", `${c.name}: open the 3D view`);
    node.addEventListener("click", () => openViewer(g, c.rank));
    node.addEventListener("keydown", (e) => {
      if (e.target === node && (e.key === "Enter" || e.key === " ")) {
        e.preventDefault();
        openViewer(g, c.rank);
      }
    });
    return node;
  }

  function renderAll() {
    const root = $("generations");
    root.replaceChildren();
    let shown = 0;
    let total = 0;
    for (const gen of generations) {
      const g = gen.index;
      const section = el("section", "generation");
      section.id = `generation-${g}`;
      if (g === state.fresh) section.classList.add("fresh");
      const head = el("div", "gen-head");
      head.append(el("h2", null, g === 0 ? "Initial population" : `Generation ${g}`));
      const visible = sorted(gen.cards.filter(passes));
      total += gen.cards.length;
      shown += visible.length;
      const count = visible.length === gen.cards.length
        ? `${gen.cards.length} ${g === 0 ? "shapes" : "offspring"}`
        : `${visible.length} of ${gen.cards.length} shown`;
      head.append(el("span", "count muted", count));
      const req = gen.settings && gen.settings.user_labels;
      if (req && req.length) {
        const r = el("span", "requires chips");
        r.title = "Every offspring of this generation was required to carry these labels";
        r.append(el("span", "muted", "required:"), ...req.map(chip));
        head.append(r);
      }
      if (gen.counts) {
        const k = gen.counts;
        const f = el("span", "funnel");
        f.title = `candidates ${k.candidates}${k.capped ? " (capped)" : ""}, generated ${k.generated}, ` +
          `placement failed ${k.failed}, missing label ${k.missing_label}, duplicate ${k.duplicate}, ` +
          `intersecting ${k.intersecting}, disconnected ${k.disconnected}, severed ${k.severed ?? 0}, loose ${k.loose ?? 0}, unstable ${k.unstable}, ${k.obstructed ? `obstructed ${k.obstructed}, ` : ""}` +
          `valid ${k.kept}, kept for diversity ${k.kept_after_diversity}`;
        f.innerHTML = "";
        f.append(
          document.createTextNode("crossovers "), el("b", null, String(k.candidates)),
          document.createTextNode(" → valid "), el("b", null, String(k.kept)),
          document.createTextNode(" → diverse "), el("b", null, String(k.kept_after_diversity)));
        head.append(f);
      }
      head.append(el("span", "spacer"));
      const limit = state.expanded.has(g) ? Infinity : PREVIEW;
      if (visible.length > PREVIEW) {
        const more = el("button", "ghost", state.expanded.has(g) ? "Show fewer" : `Show all ${visible.length}`);
        more.type = "button";
        more.addEventListener("click", () => {
          state.expanded.has(g) ? state.expanded.delete(g) : state.expanded.add(g);
          renderAll();
        });
        head.append(more);
      }
      section.append(head);
      const grid = el("div", "cards");
      visible.slice(0, limit).forEach((c) => grid.append(cardElement(g, c)));
      if (!visible.length) grid.append(el("div", "empty", "No shapes match the filters."));
      section.append(grid);
      if ((gen.rejected || []).length) {
        const toggle = el("button", "ghost rejected-toggle", state.showRejected
          ? "Hide rejected"
          : `Show rejected (${gen.rejected_total})`);
        toggle.type = "button";
        toggle.title = "The offspring this generation's filters removed, with why";
        toggle.addEventListener("click", () => {
          state.showRejected = !state.showRejected;
          renderAll();
        });
        head.insertBefore(toggle, head.querySelector(".spacer"));
        if (state.showRejected) section.append(rejectedGrid(gen));
      }
      root.append(section);
    }
    $("shown").textContent = shown === total ? `${total} shapes` : `${shown} of ${total} shapes`;
  }

  // The newest generation's rejected offspring: thumbnail, the filter and what it found.
  function rejectedGrid(gen) {
    const wrap = el("div", "rejected");
    const shownCount = gen.rejected.length;
    wrap.append(el("p", "muted", shownCount < gen.rejected_total
      ? `${shownCount} of ${gen.rejected_total} rejected offspring (those the tests in place removed first)`
      : `${gen.rejected_total} rejected offspring`));
    const grid = el("div", "cards");
    for (const r of gen.rejected) {
      const node = el("article", "card rejected-card");
      const thumb = el("div", "thumb");
      const img = el("img");
      img.src = r.thumb;
      img.alt = `crossover ${r.crossover}`;
      img.loading = "lazy";
      img.width = 256;
      img.height = 256;
      thumb.append(img, el("span", "rank", String(r.rejection).replace(/-/g, " ")));
      node.append(thumb);
      const body = el("div", "body");
      body.append(el("div", "name", `crossover ${r.crossover}`));
      body.append(el("div", "finding", r.reason || `removed by the ${String(r.rejection).replace(/-/g, " ")} filter`));
      const lineage = el("div", "lineage");
      lineage.append(el("span", `op ${r.operation}`, String(r.operation).replace(/-/g, " ")),
        document.createTextNode(` ${r.target} ← ${r.donor}: ${(r.incoming || []).join(", ") || "nothing"}`));
      body.append(lineage);
      node.append(body);
      grid.append(node);
    }
    wrap.append(grid);
    return wrap;
  }

  function reveal(g, rank, smooth = true) {
    const c = card(g, rank);
    if (!c) return;
    if (!passes(c)) {
      state.category = "";
      state.minScore = 0;
      state.labels.clear();
      $("category").value = "";
      slider.value = "0";
      $("min-score-value").textContent = "0.00";
      document.querySelectorAll("#label-filter .chip").forEach((x) => x.classList.remove("on"));
    }
    state.expanded.add(g);
    renderAll();
    const node = $(`card-${g}-${rank}`);
    if (node) {
      const box = node.getBoundingClientRect();
      window.scrollTo({
        top: Math.max(0, window.scrollY + box.top - (window.innerHeight - box.height) / 2),
        behavior: smooth ? "smooth" : "auto",
      });
      node.classList.add("flash");
    }
    openViewer(g, rank);
  }

  // ---- picks ------------------------------------------------------------------------
  function selection() {
    return {
      format: "fame-selection/1",
      run: data.run,
      generation: state.picks.generation,
      selected: [...state.picks.ranks].sort((a, b) => a - b),
      labels: [...state.requires].sort(),
    };
  }
  // The labels the picks carry (a required label must come from a parent).
  function pickedLabels() {
    const p = state.picks;
    const out = new Set();
    const gen = data.generations.find((x) => x.index === p.generation);
    if (!gen) return out;
    for (const c of gen.cards) if (p.ranks.has(c.rank)) for (const l of c.labels || []) out.add(l);
    return out;
  }
  const constraintChips = new Map();
  for (const label of Object.keys(data.palette)) {
    const c = chip(label);
    c.tabIndex = 0;
    c.setAttribute("role", "checkbox");
    c.dataset.label = label;
    const toggle = () => {
      if (c.classList.contains("off") && !state.requires.has(label)) {
        toast(`None of the picks has a ${label} part: pick a parent that has one first`, true);
        return;
      }
      state.requires.has(label) ? state.requires.delete(label) : state.requires.add(label);
      updatePicks();
    };
    c.addEventListener("click", toggle);
    c.addEventListener("keydown", (e) => (e.key === "Enter" || e.key === " ") && (e.preventDefault(), toggle()));
    constraintChips.set(label, c);
    $("constraints").append(c);
  }
  function updateConstraints() {
    const have = pickedLabels();
    const any = state.picks.ranks.size > 0;
    for (const [label, c] of constraintChips) {
      const on = state.requires.has(label);
      const off = any && !have.has(label);
      c.classList.toggle("on", on);
      c.classList.toggle("off", off);
      c.setAttribute("aria-checked", String(on));
      c.title = off
        ? `None of the picks has a ${label} part, so no offspring could be given one`
        : on
          ? `Every offspring of the next generation must have a ${label} part (click to drop)`
          : `Require a ${label} part in every offspring of the next generation`;
    }
  }
  function togglePick(g, rank, on) {
    const p = state.picks;
    if (on && p.generation !== null && p.generation !== g && p.ranks.size) {
      toast(`Parents come from one generation: picks in generation ${p.generation} were cleared`);
      p.ranks.clear();
    }
    if (on) {
      p.generation = g;
      p.ranks.add(rank);
    } else {
      p.ranks.delete(rank);
    }
    if (!p.ranks.size) p.generation = null;
    updatePicks();
    renderAll();
  }
  // The picks live in the address too (#picks=G-r1,r2), so a reload keeps them and the
  // file:// page can hand them to the served page.
  function picksFragment() {
    const p = state.picks;
    return p.ranks.size ? `picks=${p.generation}-${[...p.ranks].sort((a, b) => a - b).join(",")}` : "";
  }
  function writePicksHash() {
    const parts = location.hash.replace(/^#/, "").split("&").filter((x) => x && !x.startsWith("picks="));
    const picks = picksFragment();
    if (picks) parts.push(picks);
    const url = parts.length ? `#${parts.join("&")}` : location.pathname + location.search;
    try {
      history.replaceState(null, "", url);
    } catch (_) { /* some file:// contexts refuse; picks then last until reload */ }
  }
  function readPicksHash() {
    const m = /(?:^#|&)picks=(\d+)-([\d,]+)/.exec(location.hash);
    if (!m) return;
    const g = Number(m[1]);
    const gen = data.generations.find((x) => x.index === g);
    if (!gen) return;
    const ranks = new Set(gen.cards.map((c) => c.rank));
    const picked = m[2].split(",").filter(Boolean).map(Number).filter((r) => ranks.has(r));
    if (picked.length) state.picks = { generation: g, ranks: new Set(picked) };
  }
  // The port of `fame serve` for the file:// page's link: `?port=N` in its address (or the
  // one given before, remembered), else fame serve's default.
  function servePort() {
    const asked = Number(new URLSearchParams(location.search).get("port"));
    if (Number.isInteger(asked) && asked > 0 && asked < 65536) {
      try { localStorage.setItem("fame-serve-port", String(asked)); } catch (_) { /* no storage */ }
      return asked;
    }
    try {
      const kept = Number(localStorage.getItem("fame-serve-port"));
      if (Number.isInteger(kept) && kept > 0 && kept < 65536) return kept;
    } catch (_) { /* no storage */ }
    return 8765;
  }
  function updatePicks() {
    const n = state.picks.ranks.size;
    writePicksHash();
    const link = $("serve-link");
    link.hidden = !fromDisk || n < 2;
    link.href = `http://127.0.0.1:${servePort()}/#${picksFragment()}`;
    updateConstraints();
    const status = $("pick-status");
    status.classList.toggle("active", n > 0);
    status.textContent = n
      ? `${n} picked from ${state.picks.generation === 0 ? "the initial population" : `generation ${state.picks.generation}`}`
      : "Tick cards to pick parents";
    $("clear-picks").disabled = n === 0;
    $("download-picks").disabled = n === 0;
    $("evolve").disabled = n < 2;
    $("evolve").title = n < 2 ? "Pick at least two parents" : "Evolve the next generation from the picks";
  }
  $("clear-picks").addEventListener("click", () => {
    state.picks = { generation: null, ranks: new Set() };
    updatePicks();
    renderAll();
  });
  $("download-picks").addEventListener("click", () => {
    const s = selection();
    const blob = new Blob([JSON.stringify(s, null, 2) + "\n"], { type: "application/json" });
    const a = el("a");
    a.href = URL.createObjectURL(blob);
    a.download = `${data.run}-gen-${String(s.generation).padStart(3, "0")}-selection.json`;
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 1000);
    toast(`Saved ${a.download}: run fame evolve --parents ${a.download}`);
  });
  const evolve = $("evolve");
  evolve.hidden = fromDisk;
  evolve.addEventListener("click", async () => {
    const s = selection();
    evolve.disabled = true;
    evolve.textContent = "Evolving…";
    const next = data.generations.length;
    const started = Date.now();
    const busy = $("busy");
    const bar = $("busy-progress");
    const cancel = $("cancel");
    cancel.disabled = false;
    cancel.textContent = "Cancel";
    // What the server says the generation is doing (GET /api/progress).
    let stage = "";
    const tick = () => {
      $("busy-text").textContent =
        `Evolving generation ${next} from ${s.selected.length} parents${stage ? `: ${stage}` : "…"} ${Math.round((Date.now() - started) / 1000)} s`;
    };
    const poll = async () => {
      try {
        const p = await (await fetch("/api/progress", { cache: "no-store" })).json();
        if (!p.evolving) return;
        const names = { planning: "planning", crossovers: "crossovers", scoring: "scoring", done: "writing" };
        stage = p.total ? `${names[p.stage] || p.stage} ${p.done} / ${p.total}` : (names[p.stage] || p.stage);
        bar.hidden = !p.total;
        bar.max = Math.max(1, p.total);
        bar.value = p.done;
        tick();
      } catch (_) { /* the next poll tries again */ }
    };
    tick();
    busy.hidden = false;
    const timer = setInterval(() => { tick(); poll(); }, 400);
    const stop = () => {
      clearInterval(timer);
      busy.hidden = true;
      bar.hidden = true;
      evolve.textContent = "Evolve ▸";
      updatePicks();
    };
    cancel.onclick = async () => {
      cancel.disabled = true;
      cancel.textContent = "Cancelling…";
      try {
        await fetch("/api/cancel", { method: "POST", headers: { "Content-Type": "application/json" }, body: "{}" });
      } catch (_) { /* the evolve request still answers */ }
    };
    try {
      const response = await fetch("/api/evolve", {
        method: "POST",
        headers: { "Content-Type": "application/json" },
        body: JSON.stringify(s),
      });
      if (!response.ok) throw new Error((await response.text()) || response.statusText);
      const made = await response.json();
      if (made.cancelled) {
        stop();
        toast(`Generation ${made.index} cancelled; the run is as it was`);
        return;
      }
      state.picks = { generation: null, ranks: new Set() };
      writePicksHash();
      try {
        sessionStorage.setItem("fame-new-generation", JSON.stringify({ run: data.run, index: made.index, offspring: made.offspring }));
      } catch (_) { /* private mode: no highlight */ }
      location.reload();
    } catch (error) {
      stop();
      toast(`Evolve failed: ${error.message}`, true);
    }
  });

  // ---- 3D view ----------------------------------------------------------------------
  let viewerScript = null;
  function loadScript(src) {
    return new Promise((resolve, reject) => {
      const s = el("script");
      s.src = src;
      s.onload = () => resolve();
      s.onerror = () => reject(new Error(`cannot load ${src}`));
      document.head.append(s);
    });
  }
  function loadViewer() {
    viewerScript = viewerScript || loadScript("vendor/model-viewer-umd.min.js");
    return viewerScript;
  }
  // From file:// the GLB comes as a base64 script (browsers refuse to fetch files).
  const glbWaiting = new Map();
  window.fameGlb = function (file, base64) {
    const resolve = glbWaiting.get(file);
    if (resolve) resolve(`data:model/gltf-binary;base64,${base64}`);
  };
  function glbSource(c) {
    if (!fromDisk) return Promise.resolve(c.file);
    return new Promise((resolve, reject) => {
      glbWaiting.set(c.file, resolve);
      loadScript(c.view).catch(reject);
    });
  }
  async function openViewer(g, rank) {
    const c = card(g, rank);
    if (!c) return;
    state.open = [g, rank];
    document.querySelectorAll(".card.open").forEach((n) => n.classList.remove("open"));
    const node = $(`card-${g}-${rank}`);
    if (node) node.classList.add("open");
    $("viewer").hidden = false;
    document.body.classList.add("viewer-open");
    $("viewer-title").textContent = c.name;
    $("viewer-sub").textContent = g === 0
      ? `Initial population · ${c.parts} parts`
      : `Generation ${g} · rank ${c.rank + 1} · ${c.parts} parts`;
    const stage = $("viewer-stage");
    releaseStage();
    stage.replaceChildren(el("div", "loading", "Loading 3D view…"));
    details(g, c);
    try {
      const [src] = await Promise.all([glbSource(c), loadViewer()]);
      if (!state.open || state.open[0] !== g || state.open[1] !== rank) return;
      const mv = document.createElement("model-viewer");
      mv.setAttribute("camera-controls", "");
      mv.setAttribute("touch-action", "pan-y");
      mv.setAttribute("shadow-intensity", "0.9");
      mv.setAttribute("shadow-softness", "0.8");
      mv.setAttribute("exposure", "0.9");
      mv.setAttribute("environment-image", "neutral");
      mv.setAttribute("camera-orbit", "35deg 70deg auto");
      mv.setAttribute("interaction-prompt", "none");
      mv.setAttribute("alt", c.name);
      mv.addEventListener("load", () => stage.querySelector(".loading")?.remove());
      mv.addEventListener("error", () => {
        const l = stage.querySelector(".loading");
        if (l) l.textContent = "The 3D view could not load this GLB.";
      });
      mv.append(el("div"));
      mv.lastChild.setAttribute("slot", "progress-bar");
      mv.src = src;
      mv.dataset.source = src;
      if ((c.operation && (c.incoming_ids || []).length && state.byParent)
        || (state.showSpaces && (c.spaces || []).length)) refreshView(mv, c);
      stage.append(mv, el("div", "hint", "drag to orbit · scroll to zoom · right-drag to pan"));
    } catch (error) {
      stage.replaceChildren(el("div", "loading", `The 3D view is unavailable: ${error.message}`));
    }
  }
  // Switches the open 3D view between the shape's own colours and colours by parent.
  // The recoloured GLB of a 3D view is a blob URL: released when the view shows something
  // else or closes, so that browsing many shapes does not keep every copy in memory.
  function releaseColoured(mv) {
    if (mv && mv.dataset.blob) {
      URL.revokeObjectURL(mv.dataset.blob);
      delete mv.dataset.blob;
    }
  }
  function releaseStage() {
    $("viewer-stage").querySelectorAll("model-viewer").forEach(releaseColoured);
  }
  // Redraws the open 3D view from its GLB: parts coloured by parent and the functional
  // spaces drawn, as the toggles say, in one blob URL.
  async function refreshView(mv, c) {
    const parents = !!state.byParent && !!c.operation && (c.incoming_ids || []).length > 0;
    const spaces = !!state.showSpaces && (c.spaces || []).length > 0;
    if (!parents && !spaces) {
      mv.src = mv.dataset.source;
      releaseColoured(mv);
      delete mv.dataset.coloured;
      delete mv.dataset.spaces;
      return;
    }
    try {
      const buffer = await (await fetch(mv.dataset.source)).arrayBuffer();
      if (!mv.isConnected) return;
      const { gltf, bin } = parseGlb(buffer);
      if (parents) colourByParent(gltf, c.incoming_ids);
      const url = packGlb(gltf, spaces ? addSpaceBoxes(gltf, bin, c.spaces) : bin);
      releaseColoured(mv);
      mv.src = url;
      mv.dataset.blob = url;
      if (parents) mv.dataset.coloured = "parents";
      else delete mv.dataset.coloured;
      if (spaces) mv.dataset.spaces = String(c.spaces.reduce((n, s) => n + s.boxes.length, 0));
      else delete mv.dataset.spaces;
    } catch (error) {
      toast(`Cannot redraw the 3D view: ${error.message}`, true);
    }
  }
  // A checkbox of the 3D view's pane: `#id` (also its label's class) sets `state[key]` and
  // redraws the open view; `swatches` are `[class, text]` legend chips after `text`.
  function viewToggle(c, id, key, text, swatches) {
    const toggle = el("label", id);
    const box = el("input");
    box.type = "checkbox";
    box.id = id;
    box.checked = !!state[key];
    box.addEventListener("change", () => {
      state[key] = box.checked;
      const mv = document.querySelector("#viewer-stage model-viewer");
      if (mv) refreshView(mv, c);
    });
    toggle.append(box, document.createTextNode(text));
    swatches.forEach(([cls, label], i) => {
      if (i) toggle.append(document.createTextNode(" "));
      toggle.append(el("span", `swatch ${cls}`, label));
    });
    return toggle;
  }
  function details(g, c) {
    const d = $("viewer-details");
    d.replaceChildren();
    if (typeof c.plausibility === "number") {
      d.append(el("h3", null, "Scores"));
      const t = el("table");
      const row = (k, v) => {
        const tr = el("tr");
        tr.append(el("td", null, k), el("td", null, v));
        t.append(tr);
      };
      row("Plausibility (would keep)", fmt(c.plausibility));
      if (typeof c.paper_plausibility === "number") row("Paper's rule (best subset)", fmt(c.paper_plausibility));
      row("Multi-functionality", String(c.multi_functionality));
      for (const [name, score] of c.categories || []) row(`  ${name}`, fmt(score));
      d.append(t);
      if (c.explanation) {
        d.append(el("h3", null, "Why it ranks here"));
        const tests = el("ul", "tests-list");
        for (const [test, ok] of c.explanation.tests) {
          tests.append(el("li", ok ? "test ok" : "test fails", `${ok ? "✓" : "✗"} ${test}`));
        }
        d.append(tests);
        for (const f of c.explanation.findings || []) d.append(el("div", "finding", f));
        d.append(el("div", "muted", `${Math.round(100 * c.explanation.earned_share)} % of the surface earns its place:`));
        const parts = el("ul", "earned-list");
        for (const [name, how, cost] of c.explanation.parts) {
          const li = el("li", cost > 0 ? "earned none" : "earned", `${name}: ${how}`);
          if (cost > 0) li.append(document.createTextNode(` (costs ${Math.round(100 * cost)} % of the area)`));
          parts.append(li);
        }
        d.append(parts);
      }
    } else if ((c.categories || []).length) {
      d.append(el("h3", null, "Categories"));
      d.append(el("div", null, c.categories.map(([n]) => n).join(", ")));
    }
    d.append(el("h3", null, "Labels"));
    const chips = el("div", "chips");
    for (const l of c.labels || []) chips.append(chip(l));
    if (!(c.labels || []).length) chips.append(el("span", "muted", "none"));
    d.append(chips);
    if ((c.spaces || []).length) {
      d.append(el("h3", null, `Functional spaces (${c.spaces_category})`));
      const list = el("ul", "spaces-list");
      for (const sp of c.spaces) {
        const li = el("li", sp.obstructed ? "space blocked" : "space free");
        const how = sp.kind === "box" ? "box" : sp.kind === "pooled" ? "learned, all categories" : "learned";
        li.append(el("span", "space-label", sp.label), document.createTextNode(
          ` of ${sp.parts.join(", ")}: ${sp.obstructed ? "obstructed" : "free"}, ${Math.round(100 * sp.obstruction)} % blocked (${how})`));
        list.append(li);
      }
      d.append(list);
      d.append(viewToggle(c, "show-spaces", "showSpaces", " Draw them in the 3D view: ",
        [["space-free", "free"], ["space-blocked", "obstructed"]]));
    }
    if (c.operation) {
      d.append(el("h3", null, "Made by"));
      const p = el("div", "lineage");
      p.append(el("span", `op ${c.operation}`, c.operation.replace(/-/g, " ")), document.createTextNode(" of "));
      p.append(parentLink(c.target), document.createTextNode(" (target) with "), parentLink(c.donor),
        document.createTextNode(" (donor)"));
      if (c.placement) p.append(document.createTextNode(`, ${c.placement} placement`));
      d.append(p);
      const parts = el("div", "parts-list");
      parts.append(el("div", null, `Removed: ${(c.removed || []).join(", ") || "nothing"}`));
      parts.append(el("div", null, `Incoming: ${(c.incoming || []).join(", ") || "nothing"}`));
      for (const step of c.further || []) {
        parts.append(el("div", null, `Then from ${step.donor}: ${(step.incoming || []).join(", ") || "nothing"}`));
      }
      d.append(parts);
      if ((c.incoming_ids || []).length) {
        d.append(viewToggle(c, "by-parent", "byParent", " Colour the parts by parent: ",
          [["receiver", "receiver"], ["donor", "donor"]]));
      }
      d.append(el("h3", null, "Family tree"));
      const tree = el("ul", "tree root");
      tree.append(familyTree(c.name, 0));
      d.append(tree);
    }
    const actions = el("div", "actions");
    const picked = state.picks.generation === g && state.picks.ranks.has(c.rank);
    const pb = el("button", picked ? "" : "primary", picked ? "Unpick" : "Pick as parent");
    pb.type = "button";
    pb.addEventListener("click", () => {
      togglePick(g, c.rank, !picked);
      details(g, c);
    });
    const a = el("a", null, "Download GLB");
    a.href = c.file;
    a.download = c.file.split("/").pop();
    actions.append(pb, a);
    d.append(actions);
  }
  function closeViewer() {
    $("viewer").hidden = true;
    document.body.classList.remove("viewer-open");
    releaseStage();
    $("viewer-stage").replaceChildren();
    state.open = null;
    document.querySelectorAll(".card.open").forEach((n) => n.classList.remove("open"));
  }
  $("viewer-close").addEventListener("click", closeViewer);
  document.addEventListener("keydown", (e) => e.key === "Escape" && closeViewer());

  readPicksHash();
  updatePicks();
  renderAll();
  // After "Evolve", greet the new generation.
  try {
    const fresh = JSON.parse(sessionStorage.getItem("fame-new-generation") || "null");
    sessionStorage.removeItem("fame-new-generation");
    const section = fresh && fresh.run === data.run && $(`generation-${fresh.index}`);
    if (section) {
      state.fresh = fresh.index;
      section.classList.add("fresh");
      toast(`Generation ${fresh.index}: ${fresh.offspring} new offspring`);
    }
  } catch (_) { /* no storage */ }
  // #open=G-R opens a card (a link to one shape), e.g. index.html#open=2-0.
  const m = /open=(\d+)-(\d+)/.exec(location.hash);
  if (m) reveal(Number(m[1]), Number(m[2]), false);
})();
