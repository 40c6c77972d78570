// Copies three.js, as installed from npm at the version package-lock.json pins, into web/vendor/three/:
// the server serves web/ as it is (no build step, no CDN), so the page's three.js is committed.
// The browser test fails when the committed copy differs from the installed package.
//
// usage (from tests/web, after npm ci): node vendor_three.mjs [--check]
import {copyFileSync, mkdirSync, readFileSync, writeFileSync, existsSync} from 'node:fs';
import path from 'node:path';
import {fileURLToPath} from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const from = path.join(here, 'node_modules', 'three');
const to = path.join(here, '..', '..', 'web', 'vendor', 'three');

// Source in the npm package -> name under web/vendor/three/. three.module.js imports
// ./three.core.js; OrbitControls imports "three", which the page's import map resolves.
export const FILES = [
  ['build/three.module.js', 'three.module.js'],
  ['build/three.core.js', 'three.core.js'],
  ['examples/jsm/controls/OrbitControls.js', 'OrbitControls.js'],
  ['LICENSE', 'LICENSE.txt'],
];

/** The version of the installed package and the files that differ from the committed copy. */
export function compareVendored() {
  const version = JSON.parse(readFileSync(path.join(from, 'package.json'), 'utf8')).version;
  const differ = FILES.filter(([src, dst]) => {
    const target = path.join(to, dst);
    return !existsSync(target) || !readFileSync(path.join(from, src)).equals(readFileSync(target));
  }).map(([, dst]) => dst);
  const stamp = path.join(to, 'VERSION.txt');
  if (!existsSync(stamp) || readFileSync(stamp, 'utf8').trim() !== version) differ.push('VERSION.txt');
  return {version, differ};
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  if (!existsSync(from)) {
    console.error('three is not installed: run npm ci in tests/web first');
    process.exit(2);
  }
  if (process.argv.includes('--check')) {
    const {version, differ} = compareVendored();
    console.log(differ.length ? `web/vendor/three differs from three ${version}: ${differ.join(', ')}` : `web/vendor/three is three ${version}`);
    process.exit(differ.length ? 1 : 0);
  }
  mkdirSync(to, {recursive: true});
  for (const [src, dst] of FILES) copyFileSync(path.join(from, src), path.join(to, dst));
  const {version} = compareVendored();
  writeFileSync(path.join(to, 'VERSION.txt'), `${version}\n`);
  console.log(`web/vendor/three: three ${version}`);
}
