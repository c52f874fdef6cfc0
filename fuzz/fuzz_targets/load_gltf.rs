//! `load_gltf` on a `.gltf` or `.glb` file and the buffers beside it, written into a fresh
//! folder: the document raw bytes, or built from arbitrary fields (buffers from the GLB chunk,
//! `data:` URIs and files under hostile names, views, accessors of any count, type and sparse
//! block, meshes, node trees, instances, materials). `Ok` with valid objects or an `Error`,
//! never a file opened outside the folder.
#![no_main]

#[allow(dead_code)] // the raw objects of the other targets
mod common;
mod files;

use arbitrary::Arbitrary;
use caustics::scene::UpAxis;
use caustics::scene::load::{self, LoadOptions};
use files::{FileBody, Folder, LinkTarget, NAMES, NameRef, Num};
use libfuzzer_sys::fuzz_target;
use serde_json::{Map, Value, json};

/// An index into one of the document's lists: one it has (taken modulo its length), or any.
#[derive(Arbitrary, Debug, Clone, Copy)]
enum Ref {
    Pick(u8),
    Any(u32),
}

impl Ref {
    fn to(self, len: usize) -> Value {
        match self {
            Self::Pick(i) if len > 0 => json!(usize::from(i) % len),
            Self::Pick(i) => json!(i),
            Self::Any(i) => json!(i),
        }
    }
}

/// A byte length or offset.
#[derive(Arbitrary, Debug, Clone, Copy)]
enum Len {
    Zero,
    Small(u8),
    Aligned(u8),
    Any(u64),
}

impl Len {
    fn value(self) -> u64 {
        match self {
            Self::Zero => 0,
            Self::Small(n) => u64::from(n),
            Self::Aligned(n) => 4 * u64::from(n),
            Self::Any(n) => n,
        }
    }
}

/// An element count: small, or large (huge ones only where the loader bounds them).
#[derive(Arbitrary, Debug, Clone, Copy)]
enum Count {
    Small(u8),
    Medium(u16),
    Any(u64),
}

impl Count {
    fn value(self) -> u64 {
        match self {
            Self::Small(n) => u64::from(n),
            Self::Medium(n) => u64::from(n),
            Self::Any(n) if files::confined() => n,
            Self::Any(n) => n % 65_536,
        }
    }
}

/// Bytes of a buffer.
#[derive(Arbitrary, Debug)]
enum Blob {
    Raw(Vec<u8>),
    Floats(Vec<Num>),
    U16s(Vec<u16>),
    U32s(Vec<u32>),
    Triangles(u16),
}

impl Blob {
    fn bytes(&self) -> Vec<u8> {
        match self {
            Self::Raw(b) => b.clone(),
            Self::Floats(f) => f.iter().flat_map(|f| (f.value() as f32).to_le_bytes()).collect(),
            Self::U16s(v) => v.iter().flat_map(|v| v.to_le_bytes()).collect(),
            Self::U32s(v) => v.iter().flat_map(|v| v.to_le_bytes()).collect(),
            Self::Triangles(n) => files::triangle_bytes(usize::from(*n) * 4),
        }
    }
}

#[derive(Arbitrary, Debug)]
enum Source {
    /// The GLB binary chunk (no URI).
    Glb,
    Data {
        blob: Blob,
        header: u8,
    },
    BadData(String),
    /// A file, by a name (percent-encoded as `encoding` says).
    File {
        name: NameRef,
        encoding: u8,
    },
}

#[derive(Arbitrary, Debug)]
enum ByteLength {
    Exact,
    Less(u8),
    More(u8),
    Any(u64),
}

#[derive(Arbitrary, Debug)]
struct Buffer {
    source: Source,
    length: ByteLength,
}

#[derive(Arbitrary, Debug)]
struct View {
    buffer: Ref,
    offset: Len,
    length: Option<Len>,
    stride: Option<u8>,
    target: Option<bool>,
}

#[derive(Arbitrary, Debug, Clone, Copy)]
enum Component {
    I8,
    U8,
    I16,
    U16,
    U32,
    F32,
    Any(u32),
}

impl Component {
    fn code(self) -> u32 {
        match self {
            Self::I8 => 5120,
            Self::U8 => 5121,
            Self::I16 => 5122,
            Self::U16 => 5123,
            Self::U32 => 5125,
            Self::F32 => 5126,
            Self::Any(c) => c,
        }
    }
}

#[derive(Arbitrary, Debug)]
struct Sparse {
    count: Count,
    indices_view: Ref,
    indices_offset: Len,
    indices_component: Component,
    values_view: Ref,
    values_offset: Len,
}

#[derive(Arbitrary, Debug)]
struct Accessor {
    view: Option<Ref>,
    offset: Len,
    component: Component,
    normalized: bool,
    count: Count,
    kind: u8,
    sparse: Option<Sparse>,
    min_max: Option<(Vec<Num>, Vec<Num>)>,
}

#[derive(Arbitrary, Debug)]
struct Primitive {
    position: Option<Ref>,
    normal: Option<Ref>,
    texcoord: Option<(u8, Ref)>,
    other: Option<(u8, Ref)>,
    indices: Option<Ref>,
    mode: Option<u8>,
    material: Option<Ref>,
}

#[derive(Arbitrary, Debug)]
struct MeshDef {
    name: Option<String>,
    primitives: Vec<Primitive>,
}

#[derive(Arbitrary, Debug)]
enum Transform {
    None,
    Matrix([Num; 16]),
    Trs {
        t: Option<[Num; 3]>,
        r: Option<[Num; 4]>,
        s: Option<[Num; 3]>,
    },
}

#[derive(Arbitrary, Debug)]
struct Node {
    mesh: Option<Ref>,
    children: Vec<Ref>,
    transform: Transform,
    name: Option<String>,
}

/// `copies` nodes (at most 4,096, and 8,192 in all), each an instance of one mesh, stepped by
/// `step` along x, roots of the first scene.
#[derive(Arbitrary, Debug)]
struct Instances {
    mesh: Ref,
    copies: u16,
    step: Num,
}

#[derive(Arbitrary, Debug)]
struct MaterialDef {
    name: Option<String>,
    base: Option<[Num; 4]>,
    metallic: Option<Num>,
    roughness: Option<Num>,
    transmission: Option<Num>,
    ior: Option<Num>,
    volume: Option<([Num; 3], Num)>,
}

/// A consistent triangle grid: `n x n` quads in one buffer (a `data:` URI or the file named),
/// with normals and texture coordinates if asked, one mesh, one node.
#[derive(Arbitrary, Debug)]
struct Grid {
    n: u8,
    normals: bool,
    uvs: bool,
    file: Option<u8>,
    strip: bool,
}

#[derive(Arbitrary, Debug)]
struct Doc {
    version: Option<String>,
    grids: Vec<Grid>,
    buffers: Vec<Buffer>,
    views: Vec<View>,
    accessors: Vec<Accessor>,
    meshes: Vec<MeshDef>,
    nodes: Vec<Node>,
    instances: Vec<Instances>,
    materials: Vec<MaterialDef>,
    scenes: Vec<Vec<Ref>>,
    scene: Option<Ref>,
    required: Vec<String>,
}

#[derive(Arbitrary, Debug)]
enum Json {
    Built(Doc),
    Raw(Vec<u8>),
}

#[derive(Arbitrary, Debug)]
enum Container {
    Gltf,
    Glb {
        bin: Option<Blob>,
        fault: Option<(u8, u32)>,
    },
}

#[derive(Arbitrary, Debug)]
enum Body {
    Blob(Blob),
    Link(LinkTarget),
    Dir,
    Fifo,
}

#[derive(Arbitrary, Debug)]
struct Input {
    json: Json,
    container: Container,
    files: Vec<(u8, Body)>,
    y_up: bool,
    uv_lightmaps: bool,
    drop_degenerate: bool,
    texcoord_set: u8,
    by_extension: bool,
    budget: files::Budget,
}

fn nums<const N: usize>(n: &[Num; N]) -> Value {
    json!(n.iter().map(|n| n.value()).collect::<Vec<_>>())
}

fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for c in bytes.chunks(3) {
        let b = [c[0], *c.get(1).unwrap_or(&0), *c.get(2).unwrap_or(&0)];
        let v = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= c.len() {
                out.push(A[(v >> (18 - 6 * k)) as usize & 63] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The document as JSON, with the files the grids put in the folder.
fn build(doc: &Doc, folder: &Folder, file_sizes: &[Option<usize>; NAMES.len()], glb_len: usize) -> Value {
    let mut buffers = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut meshes = Vec::new();
    let mut nodes = Vec::new();
    let mut roots = Vec::new();
    for g in doc.grids.iter().take(4) {
        let n = usize::from(g.n % 48) + 1;
        let mut data = Vec::new();
        let vertex = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        for j in 0..=n {
            for i in 0..=n {
                for f in [i as f32, 0.0, j as f32] {
                    data.extend(f.to_le_bytes());
                }
            }
        }
        let count = (n + 1) * (n + 1);
        let mut attributes = Map::new();
        attributes.insert("POSITION".into(), json!(accessors.len()));
        accessors.push(
            json!({"bufferView": views.len(), "byteOffset": 0, "componentType": 5126, "count": count, "type": "VEC3",
            "min": [0.0, 0.0, 0.0], "max": [n as f64, 0.0, n as f64]}),
        );
        if g.normals {
            attributes.insert("NORMAL".into(), json!(accessors.len()));
            accessors.push(json!({"bufferView": views.len(), "byteOffset": data.len(), "componentType": 5126, "count": count, "type": "VEC3"}));
            for _ in 0..count {
                for f in [0.0f32, 1.0, 0.0] {
                    data.extend(f.to_le_bytes());
                }
            }
        }
        if g.uvs {
            attributes.insert("TEXCOORD_0".into(), json!(accessors.len()));
            accessors.push(json!({"bufferView": views.len(), "byteOffset": data.len(), "componentType": 5126, "count": count, "type": "VEC2"}));
            for j in 0..=n {
                for i in 0..=n {
                    for f in [i as f32 / n as f32, j as f32 / n as f32] {
                        data.extend(f.to_le_bytes());
                    }
                }
            }
        }
        let indices = accessors.len();
        let mut index_count = 0;
        if g.strip {
            // One strip per row, rows joined by degenerate triangles.
            for j in 0..n {
                for i in 0..=n {
                    for v in [vertex(i, j), vertex(i, j + 1)] {
                        data.extend(v.to_le_bytes());
                        index_count += 1;
                    }
                }
            }
        } else {
            for j in 0..n {
                for i in 0..n {
                    for v in [
                        vertex(i, j),
                        vertex(i, j + 1),
                        vertex(i + 1, j + 1),
                        vertex(i, j),
                        vertex(i + 1, j + 1),
                        vertex(i + 1, j),
                    ] {
                        data.extend(v.to_le_bytes());
                        index_count += 1;
                    }
                }
            }
        }
        let index_offset = data.len() - 4 * index_count;
        accessors.push(json!({"bufferView": views.len(), "byteOffset": index_offset, "componentType": 5125, "count": index_count, "type": "SCALAR"}));
        views.push(json!({"buffer": buffers.len(), "byteLength": data.len()}));
        let uri = match g.file {
            Some(f) => {
                let name = NAMES[usize::from(f) % NAMES.len()];
                folder.write(name, &FileBody::Bytes(data.clone()));
                files::percent(name, 3)
            }
            None => format!("data:application/octet-stream;base64,{}", base64(&data)),
        };
        buffers.push(json!({"uri": uri, "byteLength": data.len()}));
        roots.push(json!(nodes.len()));
        nodes.push(json!({"mesh": meshes.len(), "name": format!("grid {}", meshes.len())}));
        meshes.push(json!({"primitives": [{"attributes": attributes, "indices": indices, "mode": if g.strip { 5 } else { 4 }}]}));
    }
    // The lengths the fields' references are taken against.
    let total = |built: usize, more: usize| built + more;
    let n_buffers = total(buffers.len(), doc.buffers.len());
    let n_views = total(views.len(), doc.views.len());
    let n_accessors = total(accessors.len(), doc.accessors.len());
    let n_meshes = total(meshes.len(), doc.meshes.len());
    let n_nodes = total(nodes.len(), doc.nodes.len());
    let n_materials = doc.materials.len();
    for b in &doc.buffers {
        let (uri, known) = match &b.source {
            Source::Glb => (None, glb_len),
            Source::Data { blob, header } => {
                let bytes = blob.bytes();
                let head = [
                    "data:application/octet-stream;base64,",
                    "data:;base64,",
                    "data:application/gltf-buffer;base64,",
                    "data:text/plain,",
                    "DATA:application/octet-stream;base64,",
                ];
                (
                    Some(format!("{}{}", head[usize::from(*header) % head.len()], base64(&bytes))),
                    bytes.len(),
                )
            }
            Source::BadData(s) => (Some(format!("data:{s}")), 0),
            Source::File { name, encoding } => {
                let size = match name {
                    NameRef::File(i) => file_sizes[usize::from(*i) % NAMES.len()].unwrap_or(0),
                    _ => 36,
                };
                (Some(files::percent(&name.text(folder, "bin"), *encoding)), size)
            }
        };
        let length = match b.length {
            ByteLength::Exact => known as u64,
            ByteLength::Less(k) => (known as u64).saturating_sub(u64::from(k)),
            ByteLength::More(k) => known as u64 + u64::from(k),
            ByteLength::Any(n) => n,
        };
        let mut buffer = json!({"byteLength": length});
        if let Some(uri) = uri {
            buffer["uri"] = json!(uri);
        }
        buffers.push(buffer);
    }
    for v in &doc.views {
        let mut view = json!({"buffer": v.buffer.to(n_buffers), "byteOffset": v.offset.value()});
        view["byteLength"] = json!(v.length.map_or(4, Len::value));
        if let Some(s) = v.stride {
            view["byteStride"] = json!(s);
        }
        if let Some(t) = v.target {
            view["target"] = json!(if t { 34962 } else { 34963 });
        }
        views.push(view);
    }
    let kinds = ["SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4", "VEC5", ""];
    for a in &doc.accessors {
        let mut accessor = json!({"byteOffset": a.offset.value(), "componentType": a.component.code(), "count": a.count.value(),
            "type": kinds[usize::from(a.kind) % kinds.len()]});
        if a.normalized {
            accessor["normalized"] = json!(true);
        }
        if let Some(v) = a.view {
            accessor["bufferView"] = v.to(n_views);
        }
        if let Some(s) = &a.sparse {
            accessor["sparse"] = json!({"count": s.count.value(),
                "indices": {"bufferView": s.indices_view.to(n_views), "byteOffset": s.indices_offset.value(), "componentType": s.indices_component.code()},
                "values": {"bufferView": s.values_view.to(n_views), "byteOffset": s.values_offset.value()}});
        }
        if let Some((min, max)) = &a.min_max {
            accessor["min"] = json!(min.iter().map(|n| n.value()).collect::<Vec<_>>());
            accessor["max"] = json!(max.iter().map(|n| n.value()).collect::<Vec<_>>());
        }
        accessors.push(accessor);
    }
    let semantics = [
        "COLOR_0",
        "JOINTS_0",
        "WEIGHTS_0",
        "TANGENT",
        "TEXCOORD_1",
        "_CUSTOM",
        "NORMAL",
        "POSITION",
    ];
    for m in &doc.meshes {
        let primitives: Vec<Value> = m
            .primitives
            .iter()
            .map(|p| {
                let mut attributes = Map::new();
                if let Some(r) = p.position {
                    attributes.insert("POSITION".into(), r.to(n_accessors));
                }
                if let Some(r) = p.normal {
                    attributes.insert("NORMAL".into(), r.to(n_accessors));
                }
                if let Some((set, r)) = p.texcoord {
                    attributes.insert(format!("TEXCOORD_{}", set % 3), r.to(n_accessors));
                }
                if let Some((s, r)) = p.other {
                    attributes.insert(semantics[usize::from(s) % semantics.len()].into(), r.to(n_accessors));
                }
                let mut primitive = json!({"attributes": attributes});
                if let Some(r) = p.indices {
                    primitive["indices"] = r.to(n_accessors);
                }
                if let Some(mode) = p.mode {
                    primitive["mode"] = json!(if mode < 200 { mode % 8 } else { mode });
                }
                if let Some(r) = p.material {
                    primitive["material"] = r.to(n_materials);
                }
                primitive
            })
            .collect();
        let mut mesh = json!({"primitives": primitives});
        if let Some(n) = &m.name {
            mesh["name"] = json!(n);
        }
        meshes.push(mesh);
    }
    for n in &doc.nodes {
        let mut node = json!({});
        if let Some(m) = n.mesh {
            node["mesh"] = m.to(n_meshes);
        }
        if !n.children.is_empty() {
            node["children"] = json!(n.children.iter().map(|c| c.to(n_nodes)).collect::<Vec<_>>());
        }
        match &n.transform {
            Transform::None => {}
            Transform::Matrix(m) => node["matrix"] = nums(m),
            Transform::Trs { t, r, s } => {
                if let Some(t) = t {
                    node["translation"] = nums(t);
                }
                if let Some(r) = r {
                    node["rotation"] = nums(r);
                }
                if let Some(s) = s {
                    node["scale"] = nums(s);
                }
            }
        }
        if let Some(name) = &n.name {
            node["name"] = json!(name);
        }
        nodes.push(node);
    }
    // Enough instances to pass the element budget with a grid (so runs stay fast, not more).
    let mut left: u16 = if files::confined() { 8192 } else { 256 };
    for i in &doc.instances {
        let copies = (i.copies % 4097).min(left);
        left -= copies;
        for k in 0..copies {
            roots.push(json!(nodes.len()));
            nodes.push(json!({"mesh": i.mesh.to(n_meshes), "translation": [f64::from(k) * i.step.value(), 0.0, 0.0]}));
        }
    }
    let mut used = Vec::new();
    let materials: Vec<Value> = doc
        .materials
        .iter()
        .map(|m| {
            let mut pbr = json!({});
            if let Some(b) = &m.base {
                pbr["baseColorFactor"] = nums(b);
            }
            if let Some(v) = m.metallic {
                pbr["metallicFactor"] = json!(v.value());
            }
            if let Some(v) = m.roughness {
                pbr["roughnessFactor"] = json!(v.value());
            }
            let mut material = json!({"pbrMetallicRoughness": pbr});
            let mut ext = Map::new();
            if let Some(t) = m.transmission {
                ext.insert(
                    "KHR_materials_transmission".into(),
                    json!({"transmissionFactor": t.value()}),
                );
            }
            if let Some(i) = m.ior {
                ext.insert("KHR_materials_ior".into(), json!({"ior": i.value()}));
            }
            if let Some((c, d)) = &m.volume {
                ext.insert(
                    "KHR_materials_volume".into(),
                    json!({"attenuationColor": nums(c), "attenuationDistance": d.value()}),
                );
            }
            used.extend(ext.keys().cloned());
            if !ext.is_empty() {
                material["extensions"] = Value::Object(ext);
            }
            if let Some(n) = &m.name {
                material["name"] = json!(n);
            }
            material
        })
        .collect();
    used.sort();
    used.dedup();
    let mut scenes: Vec<Value> = doc
        .scenes
        .iter()
        .map(|s| json!({"nodes": s.iter().map(|r| r.to(n_nodes)).collect::<Vec<_>>()}))
        .collect();
    if !roots.is_empty() {
        match scenes.first_mut() {
            Some(s) => s["nodes"].as_array_mut().unwrap().extend(roots),
            None => scenes.push(json!({"nodes": roots})),
        }
    }
    let mut root = json!({
        "asset": {"version": doc.version.clone().unwrap_or_else(|| "2.0".into())},
        "buffers": buffers, "bufferViews": views, "accessors": accessors, "meshes": meshes,
        "nodes": nodes, "scenes": scenes, "materials": materials,
    });
    if let Some(s) = doc.scene {
        root["scene"] = s.to(doc.scenes.len().max(1));
    }
    if !used.is_empty() {
        root["extensionsUsed"] = json!(used);
    }
    if !doc.required.is_empty() {
        root["extensionsRequired"] = json!(doc.required);
    }
    root
}

/// A GLB container of `json` and `bin`, its header or chunk lengths broken as `fault` says.
fn glb(mut json: Vec<u8>, bin: Option<Vec<u8>>, fault: Option<(u8, u32)>) -> Vec<u8> {
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let mut chunks = Vec::new();
    chunks.extend((json.len() as u32).to_le_bytes());
    chunks.extend(b"JSON");
    chunks.extend(&json);
    if let Some(mut bin) = bin {
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        chunks.extend((bin.len() as u32).to_le_bytes());
        chunks.extend(b"BIN\0");
        chunks.extend(&bin);
    }
    let mut out = Vec::new();
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((12 + chunks.len() as u32).to_le_bytes());
    out.extend(chunks);
    match fault {
        None => {}
        Some((0, v)) => out[4..8].copy_from_slice(&v.to_le_bytes()),
        Some((1, v)) => out[8..12].copy_from_slice(&v.to_le_bytes()),
        Some((2, v)) => out[12..16].copy_from_slice(&v.to_le_bytes()),
        Some((3, v)) => {
            let json_end = 20 + json.len();
            if out.len() >= json_end + 4 {
                out[json_end..json_end + 4].copy_from_slice(&v.to_le_bytes());
            }
        }
        Some((_, v)) => out.truncate(v as usize % (out.len() + 1)),
    }
    out
}

fuzz_target!(|data: &[u8]| {
    if let Some((scene, bytes, others)) = files::plain_files(data) {
        let folder = Folder::new("load_gltf");
        for (name, body) in others {
            folder.write(name, &FileBody::Bytes(body));
        }
        let name = if scene.ends_with(".glb") {
            "scene.glb"
        } else {
            "scene.gltf"
        };
        let path = folder.scene.join(name);
        std::fs::write(&path, &bytes).unwrap();
        let budget = files::Budget {
            allow_shared: false,
            strict_uv_lightmaps: false,
            max_bytes: None,
            max_elements: None,
            max_vertices: None,
        };
        let options = budget.apply(&folder, LoadOptions::default());
        load_and_check(&folder, &path, &options, false, Some(&budget));
        return;
    }
    let Ok(input) = Input::arbitrary_take_rest(arbitrary::Unstructured::new(data)) else {
        return;
    };
    if input.files.len() > 8 {
        return;
    }
    let folder = Folder::new("load_gltf");
    let mut sizes = [None; NAMES.len()];
    for (name, body) in &input.files {
        let i = usize::from(*name) % NAMES.len();
        let body = match body {
            Body::Blob(b) => FileBody::Bytes(b.bytes()),
            Body::Link(t) => FileBody::Link(*t),
            Body::Dir => FileBody::Dir,
            Body::Fifo => FileBody::Fifo,
        };
        sizes[i] = folder.write(NAMES[i], &body);
    }
    let bin = match &input.container {
        Container::Glb { bin: Some(b), .. } => Some(b.bytes()),
        _ => None,
    };
    let json = match &input.json {
        Json::Built(doc) => serde_json::to_vec(&build(doc, &folder, &sizes, bin.as_ref().map_or(0, Vec::len))).unwrap(),
        Json::Raw(b) => b.clone(),
    };
    let (bytes, name) = match &input.container {
        Container::Gltf => (json, "scene.gltf"),
        Container::Glb { fault, .. } => (glb(json, bin, *fault), "scene.glb"),
    };
    let path = folder.scene.join(name);
    std::fs::write(&path, &bytes).unwrap();
    let options = LoadOptions::default()
        .up_axis(if input.y_up { UpAxis::Y } else { UpAxis::Z })
        .uv_lightmaps(input.uv_lightmaps)
        .drop_degenerate(input.drop_degenerate)
        .texcoord_set(u32::from(input.texcoord_set % 3));
    let options = input.budget.apply(&folder, options);
    load_and_check(&folder, &path, &options, input.by_extension, Some(&input.budget));
});

/// Loads `path` and checks the result.
fn load_and_check(
    folder: &Folder,
    path: &std::path::Path,
    options: &LoadOptions,
    by_extension: bool,
    budget: Option<&files::Budget>,
) {
    let (result, opened) = files::recording(|| {
        if by_extension {
            load::load(path, options)
        } else {
            load::load_gltf(path, options)
        }
    });
    if std::env::var_os("CAUSTICS_FUZZ_SHOW").is_some() {
        match &result {
            Ok(meshes) => eprintln!(
                "Ok: {:?}",
                meshes
                    .iter()
                    .map(|m| (&m.name, m.object.elements().len()))
                    .collect::<Vec<_>>()
            ),
            Err(e) => eprintln!("Err: {e}"),
        }
    }
    folder.check_opened(&opened, "load_gltf", budget.is_some_and(|b| b.allow_shared));
    if let Ok(meshes) = &result {
        files::check_meshes(meshes);
        if let Some(b) = budget {
            b.check(meshes);
        }
    }
}
