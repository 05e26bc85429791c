// A bounded time series of joint vectors for the 10 s plot: fixed capacity, oldest dropped.
export class JointHistory {
  constructor(capacity = 2048) {
    if (!(Number.isInteger(capacity) && capacity > 1)) throw new RangeError('capacity must be an integer > 1');
    this.capacity = capacity;
    this.t = new Float64Array(capacity);
    this.q = new Float64Array(capacity * 6);
    this.start = 0;
    this.size = 0;
  }

  push(t, values) {
    if (!Number.isFinite(t) || !Array.isArray(values) || values.length !== 6) return false;
    if (this.size > 0 && t < this.t[(this.start + this.size - 1) % this.capacity]) return false;  // time runs forward
    const i = (this.start + this.size) % this.capacity;
    this.t[i] = t;
    for (let j = 0; j < 6; ++j) this.q[i * 6 + j] = values[j];
    if (this.size < this.capacity) this.size += 1;
    else this.start = (this.start + 1) % this.capacity;
    return true;
  }

  clear() { this.start = 0; this.size = 0; }

  // Calls fn(t, index) for samples with t >= since, oldest first; value(index, joint) reads.
  forEachSince(since, fn) {
    for (let k = 0; k < this.size; ++k) {
      const i = (this.start + k) % this.capacity;
      if (this.t[i] >= since) fn(this.t[i], i);
    }
  }

  value(index, joint) { return this.q[index * 6 + joint]; }

  latestTime() { return this.size ? this.t[(this.start + this.size - 1) % this.capacity] : NaN; }
}

// The p-th percentile (0..100) by nearest rank; NaN for an empty list.
export function percentile(values, p) {
  if (!values.length) return NaN;
  const s = Float64Array.from(values).sort();
  const rank = Math.ceil((p / 100) * s.length);
  return s[Math.min(s.length - 1, Math.max(0, rank - 1))];
}
