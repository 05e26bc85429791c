// Client-side coalescing of pose targets: at most one target in flight; while it is, newer
// inputs overwrite one pending slot (only the newest matters). A reply, or a reply timeout,
// releases the next one. In live mode the last target is re-sent as a keepalive before the
// server's stale-command timeout would hold the arm.
// Paced (live): sends go out at most once per period, from the caller's timer (tick), not from
// the input events; with the keepalive at the same period that is a steady stream, the newest
// target each period, whatever the input or the frame rate does.
export class TargetCoalescer {
  // send(target, seq) puts it on the wire; it returns false if it could not, 'noreply' when
  // the server sends no reply for this kind of message (then nothing waits for one).
  constructor({ send, replyTimeoutMs = 400 }) {
    this.send = send;
    this.replyTimeoutMs = replyTimeoutMs;
    this.seq = 0;
    this.pending = null;       // newest unsent target
    this.pendingSince = null;  // time of the oldest input folded into it
    this.inflight = null;      // {seq, sentAt, inputAt}
    this.last = null;          // last target sent, for the keepalive
    this.lastSentAt = -Infinity;
    this.inputTimes = new Map();  // seq -> time of the input it answers (latency figures)
    this.paceMs = null;           // null: send at once (preview); else at most one per period
  }

  // A timer's ticks come a little early or late: a send is due once 3/4 of the period passed,
  // so a tick that is a millisecond early does not skip a whole period.
  pace(ms) { this.paceMs = ms > 0 ? ms : null; }
  due(now) { return this.paceMs === null || now - this.lastSentAt >= this.paceMs * 0.75; }

  submit(target, now) {
    if (this.pending === null) this.pendingSince = now;
    this.pending = target;
    this.flush(now);
  }

  flush(now) {
    // Live (paced), a reply slower than three periods does not hold the stream back: the server
    // coalesces targets itself, and a page that waited 400 ms for a busy server's reply would
    // let its 150 ms stale hold trip while the operator holds the control.
    const timeout = this.paceMs === null ? this.replyTimeoutMs : Math.min(this.replyTimeoutMs, 3 * this.paceMs);
    if (this.inflight && now - this.inflight.sentAt > timeout) this.inflight = null;
    if (this.inflight || this.pending === null || !this.due(now)) return;
    const seq = ++this.seq;
    const target = this.pending;
    const sent = this.send(target, seq);
    if (!sent) { this.seq -= 1; return; }  // stays pending; the next flush retries
    if (sent !== 'noreply') {
      this.inflight = { seq, sentAt: now };
      if (this.pendingSince !== null) this.inputTimes.set(seq, this.pendingSince);
      if (this.inputTimes.size > 64) this.inputTimes.delete(this.inputTimes.keys().next().value);
    }
    this.last = target;
    this.lastSentAt = now;
    this.pending = null;
    this.pendingSince = null;
  }

  // A reply for `seq`; returns the input time it answers (or null when it is stale).
  reply(seq, now) {
    const inputAt = this.inputTimes.has(seq) ? this.inputTimes.get(seq) : null;
    this.inputTimes.delete(seq);
    if (this.inflight && seq >= this.inflight.seq) this.inflight = null;
    this.flush(now);
    return inputAt;
  }

  // Called on a timer. keepaliveMs: when nothing went out for that long (live mode), send
  // the newest target even if a reply is still outstanding: a slow reply must not let the
  // server's stale-command timeout hold the arm. null turns the keepalive off.
  tick(now, keepaliveMs) {
    this.flush(now);
    if (keepaliveMs == null || !this.due(now) || now - this.lastSentAt < keepaliveMs * (this.paceMs === null ? 1 : 0.75)) return;
    if (this.pending === null && this.last === null) return;
    if (this.pending === null) {
      this.pending = this.last;
      this.pendingSince = null;  // a repeat answers no new input: no latency sample
    }
    this.inflight = null;
    this.flush(now);
  }

  // The link went away: nothing is in flight any more, nothing is re-sent.
  reset() {
    this.pending = null;
    this.pendingSince = null;
    this.inflight = null;
    this.last = null;
    this.lastSentAt = -Infinity;
    this.inputTimes.clear();
  }
}
