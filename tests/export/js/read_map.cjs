// Reads a tile of metroloc-export with independent readers: the LAS with the npm package copc
// (its LAS 1.4 header, VLR and point-record parsers), the Draco file with the npm package draco3d
// (Google's decoder, WebAssembly). Prints one JSON object for tests/scripts/test_export.py.
//   node read_map.cjs TILE.las TILE.drc [N]     (N: points listed from each, default 2000)
'use strict';
const fs = require('fs');
const { Las } = require('copc');
const draco3d = require('draco3d');

async function readLas(file, n) {
  const buf = new Uint8Array(fs.readFileSync(file));
  const header = Las.Header.parse(buf);
  const vlrs = await Las.Vlr.walk(async (b, e) => buf.subarray(b, e), header);
  const wktVlr = Las.Vlr.find(vlrs, 'LASF_Projection', 2112);
  let wkt = null;
  if (wktVlr) {
    const bytes = buf.subarray(wktVlr.contentOffset, wktVlr.contentOffset + wktVlr.contentLength);
    wkt = Buffer.from(bytes).toString('utf8').replace(/\0+$/, '');
  }
  const view = Las.View.create(buf.subarray(header.pointDataOffset), header);
  const get = {};
  const rgb = header.pointDataRecordFormat === 7;
  for (const d of ['X', 'Y', 'Z', 'Intensity', 'Classification', 'GpsTime', 'Overlap', 'UserData', 'ReturnNumber',
                   ...(rgb ? ['Red', 'Green', 'Blue'] : [])])
    get[d] = view.getter(d);
  const points = [];
  const step = Math.max(1, Math.floor(view.pointCount / n));
  let overlap = 0;
  for (let i = 0; i < view.pointCount; ++i) if (get.Overlap(i)) ++overlap;
  for (let i = 0; i < view.pointCount && points.length < n; i += step)
    points.push([get.X(i), get.Y(i), get.Z(i), get.Intensity(i), get.Classification(i), get.GpsTime(i), get.Overlap(i), get.UserData(i),
                 ...(rgb ? [get.Red(i), get.Green(i), get.Blue(i)] : [])]);
  return {
    pointCount: header.pointCount, pointDataRecordFormat: header.pointDataRecordFormat, globalEncoding: header.globalEncoding,
    majorVersion: header.majorVersion, minorVersion: header.minorVersion, scale: header.scale, offset: header.offset,
    min: header.min, max: header.max, pointCountByReturn: header.pointCountByReturn, viewPointCount: view.pointCount,
    vlrs: vlrs.map((v) => ({ userId: v.userId, recordId: v.recordId, length: v.contentLength })), wkt, overlapPoints: overlap,
    points,
  };
}

async function readDraco(file, n) {
  const M = await draco3d.createDecoderModule({});
  const data = new Int8Array(fs.readFileSync(file));
  const buffer = new M.DecoderBuffer();
  buffer.Init(data, data.length);
  const decoder = new M.Decoder();
  const type = decoder.GetEncodedGeometryType(buffer);
  if (type !== M.POINT_CLOUD) throw new Error(`${file}: not a Draco point cloud (type ${type})`);
  const pc = new M.PointCloud();
  const status = decoder.DecodeBufferToPointCloud(buffer, pc);
  if (!status.ok()) throw new Error(`${file}: ${status.error_msg()}`);
  const q = new M.MetadataQuerier();
  const md = decoder.GetMetadata(pc);
  const meta = {};
  for (let i = 0; i < q.NumEntries(md); ++i) {
    const name = q.GetEntryName(md, i);
    meta[name] = ['crs_wkt', 'crs_name', 'tile', 'frame'].includes(name) ? q.GetStringEntry(md, name) : q.GetDoubleEntry(md, name);
  }
  const np = pc.num_points();
  const pos = decoder.GetAttribute(pc, decoder.GetAttributeId(pc, M.POSITION));
  const xyz = new M.DracoFloat32Array();
  decoder.GetAttributeFloatForAllPoints(pc, pos, xyz);
  const intId = decoder.GetAttributeIdByMetadataEntry(pc, 'name', 'intensity');
  const inten = new M.DracoUInt16Array();
  if (intId >= 0) decoder.GetAttributeUInt16ForAllPoints(pc, decoder.GetAttribute(pc, intId), inten);
  const points = [];
  const step = Math.max(1, Math.floor(np / n));
  for (let i = 0; i < np && points.length < n; i += step)
    points.push([xyz.GetValue(3 * i), xyz.GetValue(3 * i + 1), xyz.GetValue(3 * i + 2), intId >= 0 ? inten.GetValue(i) : null]);
  const out = { numPoints: np, numAttributes: pc.num_attributes(), metadata: meta, intensityAttribute: intId >= 0, points };
  [xyz, inten, pc, q, decoder, buffer].forEach((o) => M.destroy(o));
  return out;
}

(async () => {
  const [las, drc, n] = process.argv.slice(2);
  const count = Number(n || 2000);
  const out = {};
  if (las && las !== '-') out.las = await readLas(las, count);
  if (drc && drc !== '-') out.draco = await readDraco(drc, count);
  process.stdout.write(JSON.stringify(out) + '\n');
})().catch((e) => {
  process.stderr.write(String(e.stack || e) + '\n');
  process.exit(1);
});
