//! `load_obj` on an OBJ file and the MTL (and other) files beside it, written into a fresh
//! folder: `Ok` with valid objects or an `Error`, never a file opened outside the folder.
#![no_main]

#[allow(dead_code)] // the raw objects of the other targets
mod common;
mod files;

use arbitrary::Arbitrary;
use caustics::scene::load::{self, LoadOptions};
use caustics::scene::{Material, UpAxis};
use files::{FileBody, Folder, LinkTarget, NAMES, NameRef, Num};
use libfuzzer_sys::fuzz_target;

/// Names of objects, groups and materials: a few shared ones (so that `usemtl` finds what
/// `newmtl` defined), or any.
#[derive(Arbitrary, Debug)]
enum Name {
    Pick(u8),
    Raw(String),
}

impl Name {
    fn text(&self) -> String {
        match self {
            Self::Pick(i) => ["Floor", "Glass", "m", "", "Glass Box", "Mirror"][*i as usize % 6].to_owned(),
            Self::Raw(s) => s.replace(['\n', '\r'], " "),
        }
    }
}

/// A vertex index as a face writes it: 1-based, relative (negative), 0, or any.
#[derive(Arbitrary, Debug)]
enum Index {
    Absolute(u8),
    Relative(u8),
    Zero,
    Any(i64),
}

impl Index {
    fn text(&self) -> String {
        match self {
            Self::Absolute(i) => format!("{}", u32::from(*i) + 1),
            Self::Relative(i) => format!("-{}", u32::from(*i) + 1),
            Self::Zero => "0".into(),
            Self::Any(i) => format!("{i}"),
        }
    }
}

#[derive(Arbitrary, Debug)]
enum Corner {
    V(Index),
    VT(Index, Index),
    VN(Index, Index),
    VTN(Index, Index, Index),
    Raw(String),
}

impl Corner {
    fn text(&self) -> String {
        match self {
            Self::V(v) => v.text(),
            Self::VT(v, t) => format!("{}/{}", v.text(), t.text()),
            Self::VN(v, n) => format!("{}//{}", v.text(), n.text()),
            Self::VTN(v, t, n) => format!("{}/{}/{}", v.text(), t.text(), n.text()),
            Self::Raw(s) => s.replace([' ', '\n', '\r'], ""),
        }
    }
}

#[derive(Arbitrary, Debug)]
enum ObjLine {
    V(Num, Num, Num),
    VW(Num, Num, Num, Num),
    Vt(Num, Num),
    Vt1(Num),
    Vn(Num, Num, Num),
    F(Vec<Corner>),
    L(Vec<Index>),
    P(Vec<Index>),
    O(Name),
    G(Vec<Name>),
    Usemtl(Name),
    Mtllib(Vec<NameRef>),
    S(u8),
    /// A grid of `n x n` quads written with relative indices (so it is valid anywhere in the
    /// file), with texture coordinates and normals if asked, its heights bent by `bend`.
    Grid {
        n: u8,
        vt: bool,
        vn: bool,
        bend: Num,
    },
    Raw(String),
}

impl ObjLine {
    fn write(&self, folder: &Folder, out: &mut String) {
        let nums = |n: &[Num]| n.iter().map(|n| n.text()).collect::<Vec<_>>().join(" ");
        let line = match self {
            Self::V(a, b, c) => format!("v {}", nums(&[*a, *b, *c])),
            Self::VW(a, b, c, w) => format!("v {}", nums(&[*a, *b, *c, *w])),
            Self::Vt(a, b) => format!("vt {}", nums(&[*a, *b])),
            Self::Vt1(a) => format!("vt {}", a.text()),
            Self::Vn(a, b, c) => format!("vn {}", nums(&[*a, *b, *c])),
            Self::F(c) => format!("f {}", c.iter().map(Corner::text).collect::<Vec<_>>().join(" ")),
            Self::L(i) => format!("l {}", i.iter().map(Index::text).collect::<Vec<_>>().join(" ")),
            Self::P(i) => format!("p {}", i.iter().map(Index::text).collect::<Vec<_>>().join(" ")),
            Self::O(n) => format!("o {}", n.text()),
            Self::G(n) => format!("g {}", n.iter().map(Name::text).collect::<Vec<_>>().join(" ")),
            Self::Usemtl(n) => format!("usemtl {}", n.text()),
            Self::Mtllib(names) => format!(
                "mtllib {}",
                names
                    .iter()
                    .map(|n| n.text(folder, "mtl").replace(['\n', '\r'], ""))
                    .collect::<Vec<_>>()
                    .join(" ")
            ),
            Self::S(s) => format!("s {s}"),
            Self::Grid { n, vt, vn, bend } => {
                let n = usize::from(*n % 32) + 1;
                let bend = bend.value();
                let mut s = String::new();
                for j in 0..=n {
                    for i in 0..=n {
                        let h = if (i + j) % 3 == 0 { bend } else { 0.0 };
                        s += &format!("v {i} {h} {j}\n");
                        if *vt {
                            s += &format!("vt {} {}\n", i as f64 / n as f64, j as f64 / n as f64);
                        }
                        if *vn {
                            s += "vn 0 1 0\n";
                        }
                    }
                }
                let count = (n + 1) * (n + 1);
                // Relative index of vertex (i, j): from the end of the grid's vertices.
                let at = |i: usize, j: usize| -> String {
                    let r = count - (j * (n + 1) + i);
                    match (*vt, *vn) {
                        (false, false) => format!("-{r}"),
                        (true, false) => format!("-{r}/-{r}"),
                        (false, true) => format!("-{r}//-{r}"),
                        (true, true) => format!("-{r}/-{r}/-{r}"),
                    }
                };
                for j in 0..n {
                    for i in 0..n {
                        s += &format!(
                            "f {} {} {} {}\n",
                            at(i, j),
                            at(i, j + 1),
                            at(i + 1, j + 1),
                            at(i + 1, j)
                        );
                    }
                }
                s
            }
            Self::Raw(s) => s.clone(),
        };
        out.push_str(&line);
        out.push('\n');
    }
}

#[derive(Arbitrary, Debug, Clone, Copy)]
enum ColourKey {
    Ka,
    Kd,
    Ks,
    Ke,
}

#[derive(Arbitrary, Debug)]
enum MtlLine {
    Newmtl(Name),
    Colour(ColourKey, Vec<Num>),
    Ni(Num),
    Illum(Num),
    D(Num),
    Tr(Num),
    Tf(Vec<Num>),
    Ns(Num),
    MapKd(NameRef),
    Raw(String),
}

impl MtlLine {
    fn write(&self, folder: &Folder, out: &mut String) {
        let nums = |n: &[Num]| n.iter().map(|n| n.text()).collect::<Vec<_>>().join(" ");
        let line = match self {
            Self::Newmtl(n) => format!("newmtl {}", n.text()),
            Self::Colour(k, n) => format!("{k:?} {}", nums(n)),
            Self::Ni(n) => format!("Ni {}", n.text()),
            Self::Illum(n) => format!("illum {}", n.text()),
            Self::D(n) => format!("d {}", n.text()),
            Self::Tr(n) => format!("Tr {}", n.text()),
            Self::Tf(n) => format!("Tf {}", nums(n)),
            Self::Ns(n) => format!("Ns {}", n.text()),
            Self::MapKd(n) => format!("map_Kd {}", n.text(folder, "mtl").replace(['\n', '\r'], "")),
            Self::Raw(s) => s.clone(),
        };
        out.push_str(&line);
        out.push('\n');
    }
}

#[derive(Arbitrary, Debug)]
enum Text<L> {
    Lines(Vec<L>),
    Raw(Vec<u8>),
}

#[derive(Arbitrary, Debug)]
enum Body {
    Mtl(Text<MtlLine>),
    Bytes(Vec<u8>),
    Link(LinkTarget),
    Dir,
    Fifo,
}

#[derive(Arbitrary, Debug)]
enum Override {
    None,
    Glass(Num),
    Receiver,
    Fail,
}

#[derive(Arbitrary, Debug)]
struct Input {
    obj: Text<ObjLine>,
    files: Vec<(u8, Body)>,
    y_up: bool,
    uv_lightmaps: bool,
    drop_degenerate: bool,
    material: Override,
    by_extension: bool,
    budget: files::Budget,
}

fn lines<L>(text: &Text<L>, folder: &Folder, write: impl Fn(&L, &Folder, &mut String)) -> Vec<u8> {
    match text {
        Text::Lines(lines) => {
            let mut s = String::new();
            for l in lines {
                write(l, folder, &mut s);
            }
            s.into_bytes()
        }
        Text::Raw(b) => b.clone(),
    }
}

fuzz_target!(|data: &[u8]| {
    if let Some((scene, bytes, others)) = files::plain_files(data) {
        let folder = Folder::new("load_obj");
        for (name, body) in others {
            folder.write(name, &FileBody::Bytes(body));
        }
        let name = if scene.ends_with(".glb") {
            "scene.glb"
        } else {
            "scene.obj"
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
    let folder = Folder::new("load_obj");
    for (name, body) in &input.files {
        let name = NAMES[*name as usize % NAMES.len()];
        let body = match body {
            Body::Mtl(text) => FileBody::Bytes(lines(text, &folder, MtlLine::write)),
            Body::Bytes(b) => FileBody::Bytes(b.clone()),
            Body::Link(t) => FileBody::Link(*t),
            Body::Dir => FileBody::Dir,
            Body::Fifo => FileBody::Fifo,
        };
        folder.write(name, &body);
    }
    let obj = lines(&input.obj, &folder, ObjLine::write);
    let path = folder.scene.join("scene.obj");
    std::fs::write(&path, &obj).unwrap();

    let mut options = LoadOptions::default()
        .up_axis(if input.y_up { UpAxis::Y } else { UpAxis::Z })
        .uv_lightmaps(input.uv_lightmaps)
        .drop_degenerate(input.drop_degenerate);
    options = match input.material {
        Override::None => options,
        Override::Glass(ior) => {
            let ior = ior.value() as f32;
            options.material_override(move |_, _| Material::refractive(ior))
        }
        Override::Receiver => options.material_override(|_, _| Ok(Material::receiver())),
        Override::Fail => options.material_override(|name, m| {
            if name.starts_with('G') {
                Material::refractive(f32::NAN)
            } else {
                Ok(m)
            }
        }),
    };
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
            load::load_obj(path, options)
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
    folder.check_opened(&opened, "load_obj", budget.is_some_and(|b| b.allow_shared));
    if let Ok(meshes) = &result {
        assert!(!meshes.is_empty());
        files::check_meshes(meshes);
        if let Some(b) = budget {
            b.check(meshes);
        }
        for m in meshes {
            if files::confined() {
                assert_ne!(
                    m.material_name.as_deref(),
                    Some(files::SENTINEL_MATERIAL),
                    "the sentinel MTL outside the folder was used"
                );
            }
        }
    }
}
