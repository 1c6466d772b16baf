// Builds dist/index.html: one file with the CSS and the bundled script inlined, so the same page
// serves `graph2nav view` and, with the graph inlined too, `graph2nav export-html`.
import {build} from 'esbuild';
import {mkdirSync, readFileSync, renameSync, writeFileSync} from 'node:fs';
import {dirname, join} from 'node:path';
import {fileURLToPath} from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const result = await build({
  entryPoints: [join(here, 'src/main.js')],
  bundle: true,
  minify: true,
  format: 'iife',
  target: ['es2020'],
  legalComments: 'none',
  write: false,
  logLevel: 'warning',
});
let js = result.outputFiles[0].text;
// The script is inlined in HTML: "</script" or "<!--" would end or confuse the script element.
js = js.replace(/<\/script/gi, '<\\/script').replace(/<!--/g, '<\\!--');
const css = readFileSync(join(here, 'src/style.css'), 'utf8');
const template = readFileSync(join(here, 'src/index.html'), 'utf8');
for (const marker of ['/*G2N_CSS*/', '/*G2N_JS*/', '<!--G2N_GRAPH_DATA-->']) {
  if (template.split(marker).length !== 2) throw new Error(`src/index.html must hold ${marker} exactly once`);
}
if (js.includes('<!--G2N_GRAPH_DATA-->')) throw new Error('the bundle must not contain the data marker');
const html = template.replace('/*G2N_CSS*/', () => css).replace('/*G2N_JS*/', () => js);
mkdirSync(join(here, 'dist'), {recursive: true});
const out = join(here, 'dist/index.html');
writeFileSync(`${out}.tmp`, html);
renameSync(`${out}.tmp`, out);
console.log(`viewer: wrote dist/index.html (${(html.length / 1024).toFixed(0)} KiB)`);
