// Checks that the demo is served at URL: waits for the server (up to 60 s), then fetches
// the page and the assets it needs (its script, and the pre-fractured GLB the build made)
// over HTTP. Exits 1, saying what failed, otherwise. Used by scripts/demo.sh --check.
//   node web/demo/scripts/check-served.mjs http://127.0.0.1:5173/
const base = process.argv[2];
if (!base) {
  console.error('usage: check-served.mjs URL');
  process.exit(2);
}

async function get(path) {
  const url = new URL(path, base).href;
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: HTTP ${r.status}`);
  return { url, type: r.headers.get('content-type') ?? '', body: Buffer.from(await r.arrayBuffer()) };
}

let page;
for (let waited = 0; ; waited += 250) {
  try {
    page = await get('./');
    break;
  } catch (e) {
    if (waited >= 60_000) {
      console.error(`check-served: nothing served at ${base} after 60 s (${e.cause?.code ?? e.message})`);
      process.exit(1);
    }
    await new Promise((r) => setTimeout(r, 250));
  }
}
const html = page.body.toString('utf8');
const script = html.match(/<script[^>]+src="([^"]+\.js)"/)?.[1];
const checks = [
  [/<canvas id="view">/.test(html) && page.type.includes('text/html'), `${page.url} is the demo's page`],
  [Boolean(script), `${page.url} names its script`],
];
const assets = [];
if (script) {
  const js = await get(script);
  checks.push([/javascript/.test(js.type) && js.body.length > 10_000, `${js.url} is its script (${js.body.length} bytes, ${js.type})`]);
  assets.push(js.url);
}
const glb = await get('./generated/prefractured.glb');
checks.push([glb.body.subarray(0, 4).toString('latin1') === 'glTF', `${glb.url} is a GLB (${glb.body.length} bytes)`]);
assets.push(glb.url);
const failed = checks.filter(([ok]) => !ok);
for (const [, what] of failed) console.error(`check-served: not so: ${what}`);
if (failed.length) process.exit(1);
console.log(`check-served: ${page.url} and ${assets.join(', ')} are served`);
