// The 10 s joint plot: measured joints (solid) on a canvas, redrawn at a modest rate.
import { toDisplay } from './units.js';

export const JOINT_COLOURS = ['#4aa3ff', '#ff7a59', '#5ad18a', '#f5c542', '#c77dff', '#4dd4d4'];

export function drawJointPlot(canvas, history, now, windowS, angleUnit) {
  const dpr = Math.min(window.devicePixelRatio || 1, 2);
  const w = canvas.clientWidth, h = canvas.clientHeight;
  if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
  }
  const ctx = canvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, w, h);
  const left = 38, right = 4, top = 6, bottom = 16;
  const pw = w - left - right, ph = h - top - bottom;
  const yMax = toDisplay('angle', Math.PI, angleUnit);
  const y = (v) => top + ph * (0.5 - toDisplay('angle', v, angleUnit) / (2 * yMax));
  const x = (t) => left + pw * (1 - (now - t) / windowS);
  ctx.strokeStyle = '#3a4149';
  ctx.fillStyle = '#8b949e';
  ctx.font = '12px system-ui, sans-serif';
  ctx.lineWidth = 1;
  for (const frac of [-1, -0.5, 0, 0.5, 1]) {
    const yy = y(frac * Math.PI);
    ctx.beginPath(); ctx.moveTo(left, yy); ctx.lineTo(w - right, yy); ctx.stroke();
    ctx.fillText((frac * yMax).toFixed(angleUnit === 'deg' ? 0 : 2), 2, yy + 3);
  }
  for (let s = 0; s <= windowS; s += 2) ctx.fillText(`-${windowS - s}s`, x(now - windowS + s) - 10, h - 2);
  for (let j = 0; j < 6; ++j) {
    ctx.strokeStyle = JOINT_COLOURS[j];
    ctx.beginPath();
    let started = false;
    history.forEachSince(now - windowS, (t, i) => {
      const px = x(t), py = y(history.value(i, j));
      if (started) ctx.lineTo(px, py); else { ctx.moveTo(px, py); started = true; }
    });
    ctx.stroke();
  }
}
