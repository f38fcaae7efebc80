// Bundles src/replay.js (three.js inside) and inlines it into src/replay.html: the page template
// saga embeds, with the episode's JSON to go in place of __SAGA_REPLAY_DATA__.
//   node build.mjs OUT.html [WEB_SOURCE_DIR]
// The build copies this script beside its own node_modules (npm ci of package-lock.json) and
// passes the source folder; `npm run build` in web/ uses web/ for both.
import { build } from 'esbuild';
import { readFileSync, writeFileSync, mkdirSync, renameSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const out = resolve(process.argv[2] || 'dist/replay.html');
const source = resolve(process.argv[3] || here);
const result = await build({
  entryPoints: [join(source, 'src/replay.js')], bundle: true, minify: true, format: 'iife', target: 'es2020',
  legalComments: 'none', write: false, nodePaths: [join(here, 'node_modules')], logLevel: 'warning',
});
// A script element ends at the first "</script": none may stay inside the bundle.
const script = result.outputFiles[0].text.replaceAll('</script', '<\\/script');
const html = readFileSync(join(source, 'src/replay.html'), 'utf8');
if (!html.includes('__SAGA_REPLAY_SCRIPT__') || !html.includes('__SAGA_REPLAY_DATA__'))
  throw new Error('src/replay.html lacks a placeholder');
const page = html.replace('__SAGA_REPLAY_SCRIPT__', () => script);
mkdirSync(dirname(out), { recursive: true });
writeFileSync(out + '.tmp', page);
renameSync(out + '.tmp', out);
console.log(`replay template: ${out}, ${page.length} bytes (three.js bundle ${script.length})`);
