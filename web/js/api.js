// Client of the public quadpatch HTTP API. Every call resolves, never rejects:
//   {ok: true, body}                          a 2xx answer with a JSON body
//   {ok: false, status, error: {code, message, field?}}   a typed API error or a transport failure
//   {aborted: true}                           the caller aborted it (a newer edit superseded it)

const JSON_HEADERS = {'Content-Type': 'application/json', 'Accept': 'application/json'};

async function decode(response) {
  let text;
  try {
    text = await response.text();
  } catch (e) {
    if (e.name === 'AbortError') return {aborted: true};
    return transportError(response.status, 'the answer of the server was cut off');
  }
  let body = null;
  try {
    body = JSON.parse(text);
  } catch {
    body = null;
  }
  if (response.ok && body !== null) return {ok: true, body};
  if (body && body.error && typeof body.error.message === 'string') {
    return {ok: false, status: response.status, error: body.error};
  }
  return transportError(response.status, `the server answered ${response.status} ${response.statusText}`.trim());
}

function transportError(status, message) {
  return {ok: false, status, error: {code: status ? `http_${status}` : 'network', message}};
}

async function send(path, init) {
  let response;
  try {
    response = await fetch(path, init);
  } catch (e) {
    if (e.name === 'AbortError') return {aborted: true};
    return transportError(0, 'cannot reach the quadpatch server; is it still running?');
  }
  return decode(response);
}

/** GET a JSON route. */
export function getJson(path, {signal} = {}) {
  return send(path, {method: 'GET', headers: {'Accept': 'application/json'}, signal});
}

/** POST a JSON body to a JSON route. */
export function postJson(path, body, {signal} = {}) {
  return send(path, {method: 'POST', headers: JSON_HEADERS, body: JSON.stringify(body), signal});
}

/**
 * Runs quadrangulate requests through POST /v1/batch: one entry per request, in order, each
 * {ok: true, body} or {ok: false, entry: true, error} (a typed error of that request). The editor sends the user's edits this way because a
 * batch answers 200 with a typed error per entry, so an invalid input (odd total, ...) is
 * shown from the server's own message without the browser logging a failed request.
 */
export async function quadrangulateBatch(requests, {signal} = {}) {
  const answer = await postJson('/v1/batch', {requests}, {signal});
  if (answer.aborted || !answer.ok) return answer;
  const results = answer.body.results;
  if (!Array.isArray(results) || results.length !== requests.length) {
    return transportError(200, 'the batch answer does not match the request');
  }
  return {
    ok: true,
    entries: results.map((r) => (r && r.error ? {ok: false, entry: true, error: r.error} : {ok: true, body: r})),
  };
}

/** One quadrangulate request through the batch route (see quadrangulateBatch). */
export async function quadrangulate(request, {signal} = {}) {
  const answer = await quadrangulateBatch([request], {signal});
  if (answer.aborted || !answer.ok) return answer;
  return answer.entries[0];
}

/** POST a result route with ?format=obj|svg and return the text, or an error answer. */
export async function fetchFormat(path, body, format) {
  let response;
  try {
    response = await fetch(`${path}?format=${encodeURIComponent(format)}`, {
      method: 'POST',
      headers: {'Content-Type': 'application/json'},
      body: JSON.stringify(body),
    });
  } catch {
    return transportError(0, 'cannot reach the quadpatch server; is it still running?');
  }
  if (!response.ok) return decode(response);
  return {ok: true, text: await response.text(), type: response.headers.get('Content-Type') || 'text/plain'};
}
