// Placing the slot labels of the 3D view so that none overlaps another (at the home pose
// seven wrists share a few pixels): each label is put near its anchor (the projected wrist
// point), in the first free place of a ring of candidates, further out ring by ring, and
// joined to its anchor by a leader line (drawn by scene.js). Pure (no DOM, no three.js).

export const GAP = 3;  // px kept free between two labels

const overlaps = (a, b, gap) => a.x < b.x + b.w + gap && b.x < a.x + a.w + gap && a.y < b.y + b.h + gap && b.y < a.y + a.h + gap;

// Candidate boxes of a w x h label around (ax, ay) at distance r: right, left, below-right,
// above-right, below-left, above-left, below, above.
function* candidates(ax, ay, w, h) {
  yield { x: ax + 8, y: ay - h / 2 };
  for (const r of [10, 22, 36, 52, 70, 90, 115, 145, 180, 220, 270]) {
    yield { x: ax + r, y: ay - h / 2 };
    yield { x: ax - r - w, y: ay - h / 2 };
    yield { x: ax + r * 0.7, y: ay + r * 0.7 - h / 2 };
    yield { x: ax + r * 0.7, y: ay - r * 0.7 - h / 2 };
    yield { x: ax - r * 0.7 - w, y: ay + r * 0.7 - h / 2 };
    yield { x: ax - r * 0.7 - w, y: ay - r * 0.7 - h / 2 };
    yield { x: ax - w / 2, y: ay + r };
    yield { x: ax - w / 2, y: ay - r - h };
  }
}

// items: [{id, ax, ay, w, h}] in placing order (the first gets the best place: put the chosen
// slot's label first); bounds {w, h} of the view; obstacles: boxes {x, y, w, h} to keep clear
// (the view's own tools and status overlay). Returns [{id, x, y, w, h, ax, ay}] (top-left
// corners), every box inside the bounds where it fits and none overlapping another when there
// is room: after the rings, a scan of the whole view for the free place nearest the anchor.
// The result's `crowded` is true when some label found no free place (the caller then tries
// shorter texts).
export function layoutLabels(items, bounds, obstacles = [], gap = GAP) {
  const placed = [];
  placed.crowded = false;
  const blocked = obstacles.map((o) => ({ ...o }));
  const clamp = (c, w, h) => ({
    x: Math.min(Math.max(0, c.x), Math.max(0, bounds.w - w)),
    y: Math.min(Math.max(0, c.y), Math.max(0, bounds.h - h)),
  });
  const free = (box) => !blocked.some((b) => overlaps(box, b, gap));
  for (const it of items) {
    let best = null;
    for (const c of candidates(it.ax, it.ay, it.w, it.h)) {
      const box = { ...clamp(c, it.w, it.h), w: it.w, h: it.h };
      if (free(box)) { best = box; break; }
    }
    if (!best) {
      let bestD = Infinity;
      const stepY = Math.max(4, it.h / 2), stepX = 12;
      for (let y = 0; y + it.h <= bounds.h; y += stepY) {
        for (let x = 0; x + it.w <= bounds.w; x += stepX) {
          const box = { x, y, w: it.w, h: it.h };
          const d = Math.hypot(x + it.w / 2 - it.ax, y + it.h / 2 - it.ay);
          if (d < bestD && free(box)) { bestD = d; best = box; }
        }
      }
    }
    // No room at all (a view smaller than its labels): next to the anchor, overlapping.
    if (!best) {
      placed.crowded = true;
      best = { ...clamp({ x: it.ax + 8, y: it.ay - it.h / 2 }, it.w, it.h), w: it.w, h: it.h };
    }
    blocked.push(best);
    placed.push({ id: it.id, ...best, ax: it.ax, ay: it.ay });
  }
  return placed;
}

// The point of a box nearest to (ax, ay): where a leader line from the anchor ends.
export function leaderEnd(box, ax, ay) {
  return { x: Math.min(Math.max(ax, box.x), box.x + box.w), y: Math.min(Math.max(ay, box.y), box.y + box.h) };
}
