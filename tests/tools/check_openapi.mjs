// node tests/tools/check_openapi.mjs OPENAPI ROUTES SAMPLES_DIR
// 1. every route in ROUTES ("METHOD /path/{id}" per line, printed by meshdenoise-server
//    --print-routes) is described in OPENAPI;
// 2. every SAMPLES_DIR/<Schema>.<anything>.json (real responses saved by the tests) validates
//    against components.schemas.<Schema> with ajv (JSON Schema 2020-12, as OpenAPI 3.1 uses).
// The JSON Schema documents beside OPENAPI (*.schema.json, such as the generated
// tables.schema.json) are loaded too, for the $refs into them.
// Prints one line per check and "openapi: N passed, N failed"; exits 1 on any failure.
import { readFileSync, readdirSync } from 'node:fs';
import { dirname, join } from 'node:path';
import YAML from 'yaml';
import Ajv2020 from 'ajv/dist/2020.js';
import addFormats from 'ajv-formats';

const [specFile, routesFile, samplesDir] = process.argv.slice(2);
const spec = YAML.parse(readFileSync(specFile, 'utf8'));
let passed = 0, failed = 0;
const fail = (m) => { console.log('FAIL ' + m); failed++; };

for (const line of readFileSync(routesFile, 'utf8').split('\n').filter(Boolean)) {
  const [method, path] = line.trim().split(/\s+/);
  if (spec.paths?.[path]?.[method.toLowerCase()]) passed++;
  else fail(`route ${method} ${path} is not in ${specFile}`);
}

const ajv = new Ajv2020({ strict: false, allErrors: true });
addFormats(ajv);
for (const file of readdirSync(dirname(specFile)).filter((f) => f.endsWith('.schema.json')))
  ajv.addSchema(JSON.parse(readFileSync(join(dirname(specFile), file), 'utf8')));
ajv.addSchema({ $id: 'openapi.json', components: spec.components });
for (const file of readdirSync(samplesDir).filter((f) => f.endsWith('.json'))) {
  const schema = file.split('.')[0];
  const validate = ajv.getSchema(`openapi.json#/components/schemas/${schema}`);
  if (!validate) { fail(`${file}: no schema ${schema}`); continue; }
  const data = JSON.parse(readFileSync(join(samplesDir, file), 'utf8'));
  if (validate(data)) passed++;
  else fail(`${file} does not match ${schema}: ${ajv.errorsText(validate.errors)}`);
}
// 3. the upload body lists every content type of the format table (OpenAPI names media types as
//    keys, which cannot refer to the generated schema).
const tables = ajv.getSchema('tables.schema.json')?.schema;
for (const type of tables?.$defs?.ContentType?.enum ?? []) {
  if (spec.components?.requestBodies?.Mesh?.content?.[type]) passed++;
  else fail(`content type ${type} of the format table is not in requestBodies.Mesh`);
}
console.log(`openapi: ${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
