// node tests/tools/check_draco.mjs FILE: decodes every Draco stream in FILE (a .drc, or each
// KHR_draco_mesh_compression primitive of a .glb) with Google's draco3d (an independent decoder)
// and prints one JSON line per stream: {points, faces, attributes: [{type, components, name}]}.
import { readFile } from 'node:fs/promises';
import draco3d from 'draco3d';

const file = process.argv[2];
const bytes = new Uint8Array(await readFile(file));
const module = await draco3d.createDecoderModule({});

function describe(stream) {
  const decoder = new module.Decoder();
  const buffer = new module.DecoderBuffer();
  buffer.Init(stream, stream.length);
  const type = decoder.GetEncodedGeometryType(buffer);
  if (type !== module.TRIANGULAR_MESH) throw new Error('not a triangle mesh');
  const mesh = new module.Mesh();
  const status = decoder.DecodeBufferToMesh(buffer, mesh);
  if (!status.ok()) throw new Error('decode failed: ' + status.error_msg());
  const querier = new module.MetadataQuerier();
  const attributes = [];
  for (let i = 0; i < mesh.num_attributes(); ++i) {
    const att = decoder.GetAttribute(mesh, i);
    const metadata = decoder.GetAttributeMetadata(mesh, i);
    let name = '';
    if (metadata.ptr !== 0 && querier.HasEntry(metadata, 'name')) name = querier.GetStringEntry(metadata, 'name');
    attributes.push({ type: att.attribute_type(), components: att.num_components(), unique_id: att.unique_id(), name });
  }
  const out = { points: mesh.num_points(), faces: mesh.num_faces(), attributes };
  module.destroy(mesh);
  module.destroy(buffer);
  module.destroy(decoder);
  return out;
}

if (file.endsWith('.drc')) {
  console.log(JSON.stringify(describe(bytes)));
} else {
  const view = new DataView(bytes.buffer, bytes.byteOffset);
  const jsonLength = view.getUint32(12, true);
  const gltf = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + jsonLength)));
  const binStart = 20 + jsonLength + 8;
  for (const mesh of gltf.meshes ?? []) {
    for (const prim of mesh.primitives) {
      const ext = prim.extensions?.KHR_draco_mesh_compression;
      if (!ext) continue;
      const bv = gltf.bufferViews[ext.bufferView];
      const stream = bytes.subarray(binStart + (bv.byteOffset ?? 0), binStart + (bv.byteOffset ?? 0) + bv.byteLength);
      const d = describe(stream);
      d.gltf_attributes = prim.attributes;
      d.accessor_counts = Object.fromEntries(Object.entries(prim.attributes).map(([k, v]) => [k, gltf.accessors[v].count]));
      d.draco_ids = ext.attributes;
      console.log(JSON.stringify(d));
    }
  }
}
