// mrqp replay: start-up. Inflates the inlined files, gives the library's ES modules blob URLs through an
// import map, then starts the page's module (the text of #mrqp-app). Errors are shown in the page and kept
// in window.mrqpReplay.errors.
(function () {
  'use strict';
  let resolveReady, rejectReady;
  const api = {
    ready: new Promise((res, rej) => { resolveReady = res; rejectReady = rej; }),
    errors: [],
  };
  api.ready.catch(() => {});
  window.mrqpReplay = api;

  function show(text) {
    const m = document.getElementById('message');
    if (!m) return;
    m.hidden = false;
    const p = document.createElement('p');
    p.textContent = text;
    m.appendChild(p);
  }
  function fail(what, err) {
    const text = what + ': ' + (err && err.message ? err.message : String(err));
    api.errors.push(text);
    show(text);
    rejectReady(new Error(text));
  }
  window.addEventListener('error', (e) => fail('error', e.error || e.message));
  window.addEventListener('unhandledrejection', (e) => fail('error', e.reason));

  const blocks = new Map();
  for (const s of document.querySelectorAll('script[data-asset]')) blocks.set(s.dataset.asset, s);
  const cache = new Map();

  function decode64(text) {
    const bin = atob(text.trim());
    const out = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
    return out;
  }
  async function inflate(bytes) {
    const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('gzip'));
    return new Uint8Array(await new Response(stream).arrayBuffer());
  }
  // The bytes of an inlined file (inflated), decoded once.
  function bytes(name) {
    if (!cache.has(name)) {
      const s = blocks.get(name);
      if (!s) return Promise.reject(new Error('the file has no inlined ' + name));
      const raw = decode64(s.textContent);
      cache.set(name, s.dataset.gzip === 'true' ? inflate(raw) : Promise.resolve(raw));
    }
    return cache.get(name);
  }
  const urls = new Map();
  window.mrqpAssets = {
    has: (name) => blocks.has(name),
    names: () => [...blocks.keys()],
    bytes,
    text: async (name) => new TextDecoder().decode(await bytes(name)),
    // A blob URL for an inlined file (images for the mesh loader).
    url: async (name) => {
      if (!urls.has(name)) {
        const s = blocks.get(name);
        const b = await bytes(name);
        urls.set(name, URL.createObjectURL(new Blob([b], { type: s ? s.dataset.mime : '' })));
      }
      return urls.get(name);
    },
  };

  async function start() {
    if (typeof DecompressionStream === 'undefined') {
      throw new Error('this browser has no DecompressionStream; open the file in a current Chrome, Edge, Firefox or Safari');
    }
    const imports = {};
    for (const [name, s] of blocks) {
      if (s.dataset.kind !== 'module') continue;
      imports[name] = await window.mrqpAssets.url(name);
    }
    imports.three = imports['three/build/three.module.js'];
    const map = document.createElement('script');
    map.type = 'importmap';
    map.textContent = JSON.stringify({ imports });
    document.head.appendChild(map);
    window.__mrqpStarted = { resolve: resolveReady, reject: rejectReady, fail };
    const app = document.createElement('script');
    app.type = 'module';
    app.textContent = document.getElementById('mrqp-app').textContent;
    document.body.appendChild(app);
  }
  start().catch((e) => fail('start-up', e));
})();
