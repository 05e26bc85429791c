// CPU time (ms) so far of the processes a page benchmark runs on this machine, read from /proc:
// chromium's by --type (gpu-process, renderer, browser, utility...), the server and the mock
// board (ik6r-server, ik6r-mockboard) and this bench's own node process (the input driver).
// Per frame drawn it says where a frame's work goes, and unlike frames per second it hardly
// depends on what else the machine runs. Empty where /proc cannot be read.
import fs from 'node:fs';

export function processCpuMs() {
  const byType = {};
  let dirs = [];
  try { dirs = fs.readdirSync('/proc').filter((d) => /^\d+$/.test(d)); } catch { return byType; }
  for (const d of dirs) {
    try {
      const stat = fs.readFileSync(`/proc/${d}/stat`, 'utf8');
      const comm = stat.slice(stat.indexOf('(') + 1, stat.lastIndexOf(')'));
      let type;
      if (Number(d) === process.pid) type = 'bench driver';
      else if (/^ik6r-(server|mockboard)$/.test(comm)) type = 'server + board';
      else if (/chrom/.test(comm)) type = (fs.readFileSync(`/proc/${d}/cmdline`, 'utf8').match(/--type=([a-z-]+)/) || [null, 'browser'])[1];
      else continue;
      const f = stat.slice(stat.lastIndexOf(')') + 2).split(' ');
      byType[type] = (byType[type] || 0) + (Number(f[11]) + Number(f[12])) * 10;  // USER_HZ 100
    } catch { /* the process ended */ }
  }
  return byType;
}

// What each kind of process spent between two readings, per frame, as "a / b / c" text with
// its labels, and the total.
export function cpuPerFrame(before, after, frames, kinds = ['renderer', 'gpu-process', 'browser', 'bench driver', 'server + board']) {
  const per = (k) => ((after[k] || 0) - (before[k] || 0)) / Math.max(1, frames);
  const total = Object.keys(after).reduce((s, k) => s + per(k), 0);
  return { labels: kinds.join(' / '), values: kinds.map((k) => per(k).toFixed(1)).join(' / '), total };
}
