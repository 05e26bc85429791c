// The WebSocket to the server, with automatic reconnect (exponential backoff, capped). The
// socket class and the timers are injected so the reconnect policy is unit-tested under node.
import { SUBPROTOCOL, parseServerMessage } from './protocol.js';

export function backoffDelay(attempt, baseMs = 250, maxMs = 4000) {
  return Math.min(maxMs, baseMs * 2 ** Math.max(0, attempt));
}

export class Connection {
  constructor({ url, WebSocketImpl, onMessage, onStatus, onBadMessage, timers = globalThis }) {
    this.url = url;
    this.WebSocketImpl = WebSocketImpl;
    this.onMessage = onMessage;
    this.onStatus = onStatus || (() => {});
    this.onBadMessage = onBadMessage || (() => {});
    this.timers = timers;
    this.ws = null;
    this.attempt = 0;
    this.retryTimer = null;
    this.closed = false;
    this.status = 'idle';
  }

  setStatus(s, detail) {
    this.status = s;
    this.onStatus(s, detail);
  }

  open() {
    this.closed = false;
    this.setStatus(this.attempt === 0 ? 'connecting' : 'reconnecting');
    let ws;
    try {
      ws = new this.WebSocketImpl(this.url, SUBPROTOCOL);
    } catch (e) {
      this.scheduleRetry(e.message);
      return;
    }
    this.ws = ws;
    ws.onopen = () => {
      if (ws.protocol && ws.protocol !== SUBPROTOCOL) {
        ws.close();
        this.onBadMessage(`server chose subprotocol '${ws.protocol}', expected ${SUBPROTOCOL}`);
        return;
      }
      this.attempt = 0;
      this.setStatus('connected');
    };
    ws.onmessage = (ev) => {
      if (typeof ev.data !== 'string') { this.onBadMessage('binary frame ignored'); return; }
      let msg;
      try {
        msg = parseServerMessage(ev.data);
      } catch (e) {
        this.onBadMessage(e.message);
        return;
      }
      this.onMessage(msg);
    };
    ws.onclose = (ev) => {
      if (this.ws !== ws) return;
      this.ws = null;
      if (this.closed) { this.setStatus('closed'); return; }
      this.scheduleRetry(ev && ev.reason ? ev.reason : `closed (${ev ? ev.code : '?'})`);
    };
    ws.onerror = () => { /* onclose follows and schedules the retry */ };
  }

  scheduleRetry(reason) {
    const delay = backoffDelay(this.attempt);
    this.attempt += 1;
    this.setStatus('lost', `${reason}; retry in ${delay} ms`);
    this.retryTimer = this.timers.setTimeout(() => { this.retryTimer = null; if (!this.closed) this.open(); }, delay);
  }

  // true if sent; false when there is no open socket (the caller treats it as not sent).
  send(msg) {
    const ws = this.ws;
    if (!ws || ws.readyState !== 1) return false;
    ws.send(JSON.stringify(msg));
    return true;
  }

  isOpen() { return Boolean(this.ws && this.ws.readyState === 1 && this.status === 'connected'); }

  close() {
    this.closed = true;
    if (this.retryTimer !== null) { this.timers.clearTimeout(this.retryTimer); this.retryTimer = null; }
    if (this.ws) this.ws.close();
  }
}
