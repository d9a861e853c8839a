// The studio's HTTP API from the page: JSON in and out, the bearer token on writes, errors as
// exceptions carrying the server's message ("[code] message").
let token = '';

export function setToken(value) { token = value; }
export function hasToken() { return token !== ''; }

async function check(response) {
  if (response.ok) return response;
  let message = `${response.status} ${response.statusText}`;
  try { message = (await response.json()).error || message; } catch (e) { /* not JSON */ }
  throw new Error(message);
}

export const api = {
  async get(path) { return (await check(await fetch(path))).json(); },
  async bytes(path) { return new Uint8Array(await (await check(await fetch(path))).arrayBuffer()); },
  async post(path, body) {
    const response = await fetch(path, {
      method: 'POST',
      headers: {'Content-Type': 'application/json', 'Authorization': `Bearer ${token}`},
      body: JSON.stringify(body),
    });
    return (await check(response)).json();
  },
};
