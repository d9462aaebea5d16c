// The service's REST API as the page uses it: every request carries the API key the user typed
// (kept in sessionStorage, so it goes with the tab), and a refusal becomes an Error whose message
// is the problem document's detail (RFC 9457).
const KEY = 'meshdenoise.apiKey';

export const apiKey = {
  get: () => sessionStorage.getItem(KEY) ?? '',
  set: (key) => (key ? sessionStorage.setItem(KEY, key) : sessionStorage.removeItem(KEY)),
};

export class ApiError extends Error {
  constructor(status, detail) {
    super(detail);
    this.status = status;
  }
}

function headers(extra = {}) {
  const key = apiKey.get();
  return key ? { 'X-API-Key': key, ...extra } : extra;
}

async function problemOf(res) {
  try {
    const p = await res.json();
    return new ApiError(res.status, p.detail || p.title || `HTTP ${res.status}`);
  } catch {
    return new ApiError(res.status, `HTTP ${res.status} ${res.statusText}`);
  }
}

// fetch() with the key; the response when it is 2xx, else an ApiError.
export async function call(path, options = {}) {
  const res = await fetch(path, { ...options, headers: headers(options.headers) });
  if (!res.ok) throw await problemOf(res);
  return res;
}

export const getJson = async (path) => (await call(path)).json();

// The job's events (GET /v1/jobs/{id}/events) read with fetch, since EventSource cannot send a
// key: calls onJob(job, eventName) for each; resolves with the last job when the stream ends.
export async function followEvents(id, onJob, signal) {
  const res = await call(`/v1/jobs/${id}/events`, { signal });
  const reader = res.body.pipeThrough(new TextDecoderStream()).getReader();
  let buffered = '', last = null;
  for (;;) {
    const { value, done } = await reader.read();
    if (done) return last;
    buffered += value;
    let end;
    while ((end = buffered.indexOf('\n\n')) >= 0) {
      const block = buffered.slice(0, end);
      buffered = buffered.slice(end + 2);
      let event = 'message', data = '';
      for (const line of block.split('\n')) {
        if (line.startsWith('event:')) event = line.slice(6).trim();
        else if (line.startsWith('data:')) data += line.slice(5).trim();
      }
      if (!data) continue;  // a comment (keep-alive)
      last = JSON.parse(data);
      onJob(last, event);
    }
  }
}

// The file name a response's Content-Disposition gives, else `fallback`.
export function fileNameOf(res, fallback) {
  const m = /filename="?([^";]+)"?/.exec(res.headers.get('Content-Disposition') ?? '');
  return m ? m[1] : fallback;
}
