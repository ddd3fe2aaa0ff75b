// Runs an exported policy (lookaround_weights export-onnx) in ONNX Runtime (npm onnxruntime-node)
// over recorded episodes of the C++ Agent (tests/adapters/test_onnx_reference.cpp) and compares
// every glimpse's outputs with the Agent's: the LSTM state is ONNX Runtime's own, fed forward.
//
//   NODE_PATH=BUILD/onnxruntime/node_modules node tools/weights/check_onnx.js MODEL.onnx \
//       EPISODE.safetensors... [--tolerance 1e-5]
//
// The error of an output is max |onnx - agent| / max |agent| over the batch (relative to the
// tensor's scale); exit 0 when every one is within the tolerance, 1 otherwise or on a file that
// cannot be read (named).
"use strict";
const fs = require("fs");

function fail(message) {
  console.error("check_onnx: " + message);
  process.exit(1);
}

let ort;
try {
  ort = require("onnxruntime-node");
} catch (e) {
  fail("onnxruntime-node is not installed (npm install --ignore-scripts onnxruntime-node; " +
       "scripts/onnxruntime.sh does it under the build folder): " + e.message);
}

// safetensors (DESIGN.md §11): F32 tensors only, as the C++ recorder writes them.
function readSafetensors(path) {
  const data = fs.readFileSync(path);
  if (data.length < 8) fail(path + ": not a safetensors file (" + data.length + " bytes)");
  const n = Number(data.readBigUInt64LE(0));
  if (n > data.length - 8) fail(path + ": not a safetensors file (header length " + n + ")");
  let header;
  try {
    header = JSON.parse(data.subarray(8, 8 + n).toString("utf8"));
  } catch (e) {
    fail(path + ": not a safetensors file (header: " + e.message + ")");
  }
  const meta = header.__metadata__ || {};
  delete header.__metadata__;
  const body = 8 + n, tensors = {};
  for (const [name, e] of Object.entries(header)) {
    const [b, end] = e.data_offsets;
    const count = e.shape.reduce((a, d) => a * d, 1);
    if (e.dtype !== "F32" || end - b !== 4 * count || body + end > data.length)
      fail(path + ": not a safetensors file of F32 tensors: tensor '" + name + "' is not " + count +
           " F32 values inside the file");
    const copy = new Float32Array(count);
    for (let k = 0; k < count; ++k) copy[k] = data.readFloatLE(body + b + 4 * k);
    tensors[name] = { shape: e.shape, data: copy };
  }
  return { tensors, meta };
}

function relError(got, want) {
  let diff = 0, scale = 0;
  for (let k = 0; k < want.length; ++k) {
    diff = Math.max(diff, Math.abs(got[k] - want[k]));
    scale = Math.max(scale, Math.abs(want[k]));
  }
  return diff / Math.max(scale, 1e-30);
}

function softmaxRows(logits, rows) {
  const cols = logits.length / rows, out = new Float64Array(logits.length);
  for (let r = 0; r < rows; ++r) {
    let m = -Infinity, s = 0;
    for (let c = 0; c < cols; ++c) m = Math.max(m, logits[r * cols + c]);
    for (let c = 0; c < cols; ++c) s += (out[r * cols + c] = Math.exp(logits[r * cols + c] - m));
    for (let c = 0; c < cols; ++c) out[r * cols + c] /= s;
  }
  return out;
}

async function check(modelPath, episodePath, tolerance) {
  let session;
  try {
    session = await ort.InferenceSession.create(modelPath);
  } catch (e) {
    fail(modelPath + ": ONNX Runtime cannot load it as a model: " + e.message);
  }
  const ep = readSafetensors(episodePath);
  const T = Number(ep.meta.glimpses), B = Number(ep.meta.batch), H = 256;
  const step = session.outputNames.includes("prediction");
  const names = ["logits", "probabilities", "value", "h", "c"].concat(step ? ["prediction"] : []);
  const worst = Object.fromEntries(names.map((n) => [n, 0]));
  let h = new Float32Array(B * H), c = new Float32Array(B * H);
  for (let t = 0; t < T; ++t) {
    const get = (n) => ep.tensors[n + "/" + t] || fail(episodePath + ": no tensor " + n + "/" + t);
    const feed = (n) => new ort.Tensor("float32", get(n).data, get(n).shape);
    const out = await session.run({
      view: feed("view"), proprioception: feed("proprioception"), time: feed("time"),
      h: new ort.Tensor("float32", h, [B, H]), c: new ort.Tensor("float32", c, [B, H]),
    });
    const want = {
      logits: get("logits").data, value: get("value").data, h: get("h").data, c: get("c").data,
      probabilities: softmaxRows(get("logits").data, B),
    };
    if (step) want.prediction = get("prediction").data;
    const got = { ...Object.fromEntries(Object.entries(out).map(([k, v]) => [k, v.data])) };
    got.h = out.h_out.data;
    got.c = out.c_out.data;
    for (const n of names) worst[n] = Math.max(worst[n], relError(got[n], want[n]));
    h = Float32Array.from(out.h_out.data);
    c = Float32Array.from(out.c_out.data);
  }
  const ok = names.every((n) => worst[n] <= tolerance);
  console.log(`${ok ? "ok  " : "FAIL"} ${modelPath.split("/").pop()} on ` +
              `${episodePath.split("/").pop()} (batch ${B}, ${T} glimpses): worst relative ` +
              names.map((n) => `${n} ${worst[n].toExponential(2)}`).join(", ") +
              ` (tolerance ${tolerance})`);
  return ok;
}

(async () => {
  const args = process.argv.slice(2);
  let tolerance = 1e-5;
  const at = args.indexOf("--tolerance");
  if (at >= 0) tolerance = Number(args.splice(at, 2)[1]);
  if (args.length < 2) fail("usage: check_onnx.js MODEL.onnx EPISODE.safetensors... [--tolerance X]");
  let passed = 0, failed = 0;
  for (const episode of args.slice(1))
    (await check(args[0], episode, tolerance)) ? ++passed : ++failed;
  console.log(`${passed} passed, ${failed} failed`);
  process.exit(failed ? 1 : 0);
})();
