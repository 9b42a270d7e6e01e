//! `npar-ref`: the course's reference implementations on the command line, and the
//! instructor's tools (fixtures, calibration photos, the student kit). Parses arguments, calls
//! the `npar_ref` library, prints. Built only with the `instructor` feature: it writes
//! canonical files for any photo and never goes to students. See the README for the command
//! lines.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use npar_ref::assignment::filters::EdgeThresholds;
use npar_ref::assignment::{self, Assignment, ProjectRoot};
use npar_ref::edge::{self, Direction, EdgeMethod, EdgeOptions, Thinning, Threshold};
use npar_ref::filters::{
    self, Boundary, FilterMode, GradientMethod, ImfilterOptions, Kernel, OutputSize, PadDirection,
    Shape,
};
use npar_ref::fixtures::{self, FixtureOptions, WorkingSize};
use npar_ref::formats::{self, npy};
use npar_ref::halftone::{self, HalftoneParams};
use npar_ref::impressionist::{self, ImpressionistParams};
use npar_ref::line_drawing::{self, EtfParams, FdogParams, LinesParams};
use npar_ref::oil::{self, OilParams};
use npar_ref::pixelart::{self, PixelartParams, Setting};
use npar_ref::stipple::{self, StippleParams};
use npar_ref::tessellation::{self, FieldChoice, Intermediates, SeedLayout, TessellationParams};
use npar_ref::tsp;

#[derive(Parser)]
#[command(
    name = "npar-ref",
    version,
    about = "Reference implementations of the NPAR course assignments"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Assignment 1: MATLAB-style conv2, imfilter, padarray, fspecial, imgradient,
    /// imgradientxy, edge.
    #[command(visible_alias = "a1", alias = "a1-filters")]
    Filters(FiltersCommand),
    /// All eight assignments into OUT/<assignment folder>/<input stem>/.
    All {
        /// The photo; without it, each assignment's bundled fixture photos.
        #[arg(long)]
        input: Option<PathBuf>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Assignment 2: halftoning by recursive density subdivision (Ahmed 2014).
    #[command(visible_alias = "a2", alias = "a2-halftone")]
    Halftone(HalftoneCommand),
    /// Assignment 3: coherent line drawing, ETF + FDoG (Kang, Lee, Chui, NPAR 2007).
    #[command(visible_alias = "a3", alias = "a3-lines")]
    Lines(LinesCommand),
    /// Assignment 5: weighted Voronoi stippling and Voronoi mosaics by Lloyd's method
    /// (Secord 2002).
    #[command(visible_alias = "a5", alias = "a5-mosaic")]
    Mosaic(MosaicCommand),
    /// Assignment 6: impressionist strokes (Litwinowicz 1997).
    #[command(visible_alias = "a6", alias = "a6-impressionist")]
    Impressionist(ImpressionistCommand),
    /// Assignment 7: oil-paint relief (Hertzmann, "Fast Paint Texture", NPAR 2002).
    #[command(visible_alias = "a7", alias = "a7-oil")]
    Oil(OilCommand),
    /// Assignment 4: tessellation by particles tracing curves (Li & Mould 2011).
    #[command(visible_alias = "a4", alias = "a4-tessellation")]
    Tessellation(TessellationCommand),
    /// Assignment 8: pixel art by SLIC superpixels and a deterministic-annealing palette
    /// (Gerstner et al. 2012).
    #[command(visible_alias = "a8", alias = "a8-pixelart")]
    Pixelart(PixelartCommand),
    /// Regenerate the fixtures from assignments/*/assignment.toml.
    ///
    /// Private fixtures (--inputs DIR): every *.png of DIR, for every assignment. A photo
    /// larger than the course's working size (256 px on its longer side, the size every rubric
    /// threshold and size-dependent parameter was calibrated at) is first resized so that its
    /// longer side is 256 px, keeping the aspect ratio (Lanczos, as the committed photos were
    /// made); OUT/inputs/<stem>.png holds the photo the fixtures were made from (what students,
    /// --run and --python are handed), and each params.json of that photo records it:
    /// "photo": {"original_size": [W, H], "working_size": [w, h], "resized": true}. Photos of
    /// at most 256 px are copied unchanged and their fixtures have no "photo" key. A photo is
    /// never resized onto itself (--inputs must not be OUT/inputs).
    #[command(verbatim_doc_comment)]
    Fixtures {
        /// Folder of input photos (default: fixtures/inputs with the photos each manifest lists;
        /// given: every *.png in it, for private fixtures).
        #[arg(long)]
        inputs: Option<PathBuf>,
        /// Output folder (default: the project's fixtures/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Only this assignment (id or name).
        #[arg(long)]
        assignment: Option<Assignment>,
        /// Regenerate into a temporary folder and list every file that differs; exit 1 if any.
        #[arg(long)]
        check: bool,
        /// Resize photos whose longer side exceeds PX to PX (keeping the aspect ratio) before
        /// anything else; 0 or "full" keeps every photo at full size, where the rubrics were
        /// not calibrated (at 1-2 Mpx A5's Lloyd iterations stop unconverged and A2's dots carry
        /// too little ink, and the grader turns those checks neutral).
        #[arg(long, value_name = "PX", default_value_t = WorkingSize::default())]
        working_size: WorkingSize,
    },
    /// Write the student kit: the repository students clone or get as a template.
    ///
    /// Handouts (instructor-only passages removed), starter.py, driver.py and assignment.toml of
    /// every assignment, the public fixtures (the photos the rubrics name, what is handed out
    /// with them and their canonical files), the GitHub Actions workflow with tools/grade.sh,
    /// the student wheel in tools/ and a README whose two commands install the grader and
    /// self-check a module. No reference source, calibration case, private fixture or npar-ref.
    #[command(verbatim_doc_comment)]
    StudentKit {
        /// The folder to write (new or empty).
        #[arg(long)]
        out: PathBuf,
        /// The student wheel, npar_toolkit-*.whl (`maturin build --release -m wheel/Cargo.toml
        /// --target-dir target/student`); its npar-grade must be the student build of this
        /// version.
        #[arg(long)]
        wheel: PathBuf,
    },
    /// Write the synthetic calibration photos (calibration/photos/LICENSES.md lists them).
    CalibrationPhotos {
        /// Output folder (default: the project's calibration/photos/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Also the two large ones (1–2 Mpx) that are drawn at run time and never committed.
        #[arg(long)]
        large: bool,
    },
}

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
struct FiltersCommand {
    #[command(subcommand)]
    tool: Option<FilterTool>,
    /// The photo for the Assignment 1 canonical set.
    #[arg(long, required = true)]
    input: Option<PathBuf>,
    /// Output folder for the canonical set.
    #[arg(long, required = true)]
    out: Option<PathBuf>,
    /// The kernel K as a .npy matrix (default: the 4×3 kernel of assignment.toml).
    #[arg(long)]
    kernel: Option<PathBuf>,
}

#[derive(Args)]
struct HalftoneCommand {
    /// The photo.
    #[arg(long)]
    input: PathBuf,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Subdivision depth: 2^depth regions (12: 4,096 dots).
    #[arg(long, default_value_t = HalftoneParams::default().depth)]
    depth: u32,
    /// Dot radius in px (dots style).
    #[arg(long, default_value_t = HalftoneParams::default().dot_radius)]
    dot_radius: f64,
    /// Line width in px (edges, tiles, loops, path).
    #[arg(long, default_value_t = HalftoneParams::default().line_width)]
    line_width: f64,
    /// Inset in px of tiles and loops.
    #[arg(long, default_value_t = HalftoneParams::default().inset)]
    inset: f64,
    /// An external tour for the path style (Concorde .sol or TSPLIB TOUR_SECTION) instead of
    /// the built-in TSP solver.
    #[arg(long)]
    tour: Option<PathBuf>,
}

#[derive(Args)]
struct LinesCommand {
    /// The photo.
    #[arg(long)]
    input: PathBuf,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// ETF neighbourhood radius r in px, ‖x − y‖ < r (Eq. 2; 5 is the authors' kernel).
    #[arg(long, default_value_t = EtfParams::default().radius)]
    etf_radius: f64,
    /// ETF magnitude-weight steepness η (Eq. 3; Kang et al. 2007 Sec. 2).
    #[arg(long, default_value_t = EtfParams::default().eta)]
    eta: f64,
    /// ETF refinement passes (Eq. 1; the paper iterates 2 or 3 times, Sec. 2).
    #[arg(long, default_value_t = EtfParams::default().iterations)]
    etf_iterations: u32,
    /// σ_m in px, Gaussian along the flow (Eq. 7; the default is the paper's typical setting).
    #[arg(long, default_value_t = FdogParams::default().sigma_m)]
    sigma_m: f64,
    /// σ_c in px, DoG centre across the flow, σ_s = 1.6 σ_c (Eq. 8; the default is the paper's typical setting).
    #[arg(long, default_value_t = FdogParams::default().sigma_c)]
    sigma_c: f64,
    /// ρ, weight of the surround Gaussian (Eq. 8; Sec. 3.1).
    #[arg(long, default_value_t = FdogParams::default().rho)]
    rho: f64,
    /// τ: black where H < 0 and 1 + tanh(H) < τ (Eq. 10; the default is for gray in [0, 1]).
    #[arg(long, default_value_t = FdogParams::default().tau)]
    tau: f64,
    /// FDoG passes, lines superimposed on the photo between passes (Sec. 3.2).
    #[arg(long, default_value_t = FdogParams::default().iterations)]
    fdog_iterations: u32,
    /// Half length in steps of the LIC kernel of etf_lic.png.
    #[arg(long, default_value_t = LinesParams::default().lic_length)]
    lic_length: usize,
    /// Seed of the LIC noise.
    #[arg(long, default_value_t = LinesParams::default().seed)]
    seed: u64,
}

#[derive(Args)]
struct MosaicCommand {
    /// The photo.
    #[arg(long)]
    input: PathBuf,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Number of sites N [default: 2000, or the length of --initial] (Secord 2002 uses
    /// 1,000-20,000).
    #[arg(long)]
    sites: Option<usize>,
    /// Initial sites as an (N, 2) .npy of (x, y), e.g. the handed-out initial_points.npy
    /// (default: N points drawn by the density with --seed).
    #[arg(long)]
    initial: Option<PathBuf>,
    /// Stop Lloyd's method once the mean site displacement is below this, px.
    #[arg(long, default_value_t = StippleParams::default().epsilon)]
    epsilon: f64,
    /// Iteration cap of Lloyd's method.
    #[arg(long, default_value_t = StippleParams::default().max_iterations)]
    max_iterations: usize,
    /// Stipple radius in px (constant, as in Secord 2002).
    #[arg(long, default_value_t = StippleParams::default().dot_radius)]
    dot_radius: f64,
    /// Seed of the initial sites.
    #[arg(long, default_value_t = StippleParams::default().seed)]
    seed: u64,
}

#[derive(Args)]
struct TessellationCommand {
    /// The photo.
    #[arg(long)]
    input: PathBuf,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// An (H, W, 2) edge tangent flow instead of the one computed from the photo (Kang et al.
    /// 2007 defaults).
    #[arg(long)]
    etf: Option<PathBuf>,
    /// (N, 2) seeds (x, y) in px, grown in this order, instead of the computed layout.
    #[arg(long)]
    seeds: Option<PathBuf>,
    /// Fields to tessellate with (both: Li & Mould's image-guided and Lorentz tilings).
    #[arg(long, value_enum, default_value_t = FieldArg::Both)]
    field: FieldArg,
    /// Seed layout when --seeds is absent (halftone: Assignment 2's points).
    #[arg(long, value_enum, default_value_t = LayoutArg::Halftone)]
    seed_layout: LayoutArg,
    /// Halftone depth: 2^depth seeds (9: 512 seeds, tiles of 10–20 px on 256 px).
    #[arg(long, default_value_t = TessellationParams::default().seed_depth)]
    seed_depth: u32,
    /// Grid spacing in px of the grid layout.
    #[arg(long, default_value_t = TessellationParams::default().grid_spacing)]
    grid_spacing: f64,
    /// Particle step in px, in (0, 1] (1: 8-connected curves).
    #[arg(long, default_value_t = TessellationParams::default().step)]
    step: f64,
    /// Steps of each half-curve, at most 500 (500: q(t) = s (500 - t)^0.8 needs t <= 500).
    #[arg(long, default_value_t = TessellationParams::default().max_steps)]
    max_steps: usize,
    /// Charge scale s of q(t) = s (500 - t)^0.8, 1/px (5e-4: turning radius 14 px at
    /// the start; Xu & Mould 2009).
    #[arg(long, default_value_t = TessellationParams::default().charge_scale)]
    charge_scale: f64,
    /// Seed of the random order of the computed seeds.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

#[derive(Clone, Copy, ValueEnum)]
enum FieldArg {
    Etf,
    Lorentz,
    Both,
}

#[derive(Clone, Copy, ValueEnum)]
enum LayoutArg {
    Halftone,
    Grid,
}

#[derive(Args)]
struct PixelartCommand {
    /// The photo.
    #[arg(long)]
    input: PathBuf,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Output width in pixels (paper Fig. 1).
    #[arg(long, default_value_t = PixelartParams::default().width)]
    width: usize,
    /// Output height in pixels (paper Fig. 1).
    #[arg(long, default_value_t = PixelartParams::default().height)]
    height: usize,
    /// Palette size K (paper Fig. 1).
    #[arg(long, default_value_t = PixelartParams::default().colors)]
    colors: usize,
    /// More settings WxH:K, comma-separated, written as pixelart_WxH.png etc.; `none` for none.
    #[arg(long, value_delimiter = ',', default_value = "11x16:6", value_parser = parse_setting)]
    also: Vec<Option<Setting>>,
    /// m of Eq. 1, weight of the spatial distance (paper §4.2).
    #[arg(long, default_value_t = PixelartParams::default().m)]
    m: f64,
    /// Cooling factor α (paper §4.4).
    #[arg(long, default_value_t = PixelartParams::default().alpha)]
    alpha: f64,
    /// Final temperature T_f (paper §4.4).
    #[arg(long, default_value_t = PixelartParams::default().t_final)]
    t_final: f64,
    /// Palette convergence ε_palette, Lab units (paper §4.4).
    #[arg(long, default_value_t = PixelartParams::default().epsilon_palette)]
    epsilon_palette: f64,
    /// Sub-cluster split distance ε_cluster, Lab units (the authors' code's).
    #[arg(long, default_value_t = PixelartParams::default().epsilon_cluster)]
    epsilon_cluster: f64,
    /// Sub-cluster perturbation δ, Lab units (the authors' code's).
    #[arg(long, default_value_t = PixelartParams::default().perturbation)]
    perturbation: f64,
    /// Laplacian smoothing of superpixel positions (the authors' code's).
    #[arg(long, default_value_t = PixelartParams::default().smooth_position)]
    smooth_position: f64,
    /// Bilateral σ of superpixel colours, Lab units (the authors' code's).
    #[arg(long, default_value_t = PixelartParams::default().sigma_color)]
    sigma_color: f64,
    /// Bilateral σ of superpixel positions, output pixels (the authors' code's).
    #[arg(long, default_value_t = PixelartParams::default().sigma_position)]
    sigma_position: f64,
    /// Saturation post-process β on a*, b* (paper, post-process).
    #[arg(long, default_value_t = PixelartParams::default().saturation)]
    saturation: f64,
    /// Safety cap on iterations.
    #[arg(long, default_value_t = PixelartParams::default().max_iterations)]
    max_iterations: usize,
}

fn parse_setting(s: &str) -> Result<Option<Setting>, String> {
    if s.trim().eq_ignore_ascii_case("none") {
        Ok(None)
    } else {
        Setting::parse(s).map(Some)
    }
}

/// Assignment 6's flags; defaults from Litwinowicz 1997 (Sec. 3.1–3.3).
#[derive(Args)]
struct ImpressionistCommand {
    /// The photo (read as RGB).
    #[arg(long)]
    input: PathBuf,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    params: ImpressionistFlags,
}

#[derive(Args)]
struct ImpressionistFlags {
    /// Grid spacing of the stroke centres in px (paper: a few px).
    #[arg(long, default_value_t = ImpressionistParams::default().spacing)]
    spacing: usize,
    /// Shortest stroke length in px (the paper's).
    #[arg(long, default_value_t = ImpressionistParams::default().length_min)]
    length_min: f64,
    /// Longest stroke length in px (the paper's).
    #[arg(long, default_value_t = ImpressionistParams::default().length_max)]
    length_max: f64,
    /// Smallest brush radius in px (the paper's).
    #[arg(long, default_value_t = ImpressionistParams::default().radius_min)]
    radius_min: f64,
    /// Largest brush radius in px (the paper's).
    #[arg(long, default_value_t = ImpressionistParams::default().radius_max)]
    radius_max: f64,
    /// Largest angle perturbation in degrees (the paper's).
    #[arg(long, default_value_t = ImpressionistParams::default().angle_jitter)]
    angle_jitter: f64,
    /// Largest r, g, b perturbation in levels of 255 (the paper's).
    #[arg(long, default_value_t = ImpressionistParams::default().colour_jitter)]
    colour_jitter: f64,
    /// Largest relative intensity change (paper: 0.15, scale in [0.85, 1.15]).
    #[arg(long, default_value_t = ImpressionistParams::default().intensity_jitter)]
    intensity_jitter: f64,
    /// Gaussian smoothing σ in px before the Sobel gradients (our choice).
    #[arg(long, default_value_t = ImpressionistParams::default().sigma)]
    sigma: f64,
    /// Edge magnitude from which strokes are clipped (Sobel units; our choice).
    #[arg(long, default_value_t = ImpressionistParams::default().edge_threshold)]
    edge_threshold: f64,
    /// Seed of the random generator (ChaCha8).
    #[arg(long, default_value_t = ImpressionistParams::default().seed)]
    seed: u64,
}

impl ImpressionistFlags {
    fn params(&self) -> ImpressionistParams {
        ImpressionistParams {
            spacing: self.spacing,
            length_min: self.length_min,
            length_max: self.length_max,
            radius_min: self.radius_min,
            radius_max: self.radius_max,
            angle_jitter: self.angle_jitter,
            colour_jitter: self.colour_jitter,
            intensity_jitter: self.intensity_jitter,
            sigma: self.sigma,
            edge_threshold: self.edge_threshold,
            seed: self.seed,
        }
    }
}

/// Assignment 7's flags; Hertzmann 2002 gives no numbers, the defaults are ours (see OilParams).
#[derive(Args)]
struct OilCommand {
    /// The photo (read as RGB; used to make the strokes when --strokes is not given).
    #[arg(long)]
    input: PathBuf,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Assignment 6's strokes.json (default: run Assignment 6 first, writing its files to OUT).
    #[arg(long, requires = "painting")]
    strokes: Option<PathBuf>,
    /// Assignment 6's painting.png, painted from --strokes.
    #[arg(long, requires = "strokes")]
    painting: Option<PathBuf>,
    /// Direction towards the light, X,Y,Z (x right, y down, z to the viewer).
    #[arg(long, value_parser = parse_light, default_value = "-1,-1,2")]
    light: [f64; 3],
    /// Ambient coefficient ka (our choice).
    #[arg(long, default_value_t = OilParams::default().ambient)]
    ambient: f64,
    /// Diffuse coefficient kd (our choice).
    #[arg(long, default_value_t = OilParams::default().diffuse)]
    diffuse: f64,
    /// Specular coefficient ks (our choice).
    #[arg(long, default_value_t = OilParams::default().specular)]
    specular: f64,
    /// Phong exponent (our choice).
    #[arg(long, default_value_t = OilParams::default().shininess)]
    shininess: f64,
    /// Paint height in px of a height-map texel of 1 (our choice).
    #[arg(long, default_value_t = OilParams::default().height_scale)]
    height_scale: f64,
    /// Seed of the procedural brush texture (ChaCha8).
    #[arg(long, default_value_t = OilParams::default().seed)]
    seed: u64,
}

fn parse_light(s: &str) -> Result<[f64; 3], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>().map_err(|e| format!("'{p}': {e}")))
        .collect::<Result<_, _>>()?;
    <[f64; 3]>::try_from(v).map_err(|_| format!("'{s}' is not X,Y,Z"))
}

fn oil_command(cmd: OilCommand) -> Result<(), String> {
    let params = OilParams {
        light: cmd.light,
        ambient: cmd.ambient,
        diffuse: cmd.diffuse,
        specular: cmd.specular,
        shininess: cmd.shininess,
        height_scale: cmd.height_scale,
        seed: cmd.seed,
    };
    params.validate()?;
    match (cmd.strokes, cmd.painting) {
        (Some(strokes), Some(painting)) => {
            let list = impressionist::StrokeList::read(&strokes).map_err(|e| e.to_string())?;
            let painting = formats::png::read_rgb(&painting).map_err(|e| e.to_string())?;
            oil::run_with(&list, painting.view(), &cmd.out, &params)
        }
        _ => oil::run(&cmd.input, &cmd.out, &params),
    }
    .map_err(|e| e.to_string())
}

#[derive(Subcommand)]
enum FilterTool {
    /// conv2(A, B, shape), or with three inputs the separable conv2(u, v, A, shape).
    ///
    /// Two inputs A B: the full 2-D convolution of A with B, cropped to --shape. Three inputs
    /// U V A: each column of A convolved with the vector U, then each row of the result with
    /// the vector V, i.e. conv2(U(:) * V(:)', A, shape). A and B are .npy arrays or .png
    /// images (read as gray); U and V are .npy vectors, (N,), (1, N) or (N, 1).
    Conv2 {
        /// A (two inputs), or the vector U (three inputs).
        #[arg(value_name = "A|U")]
        first: PathBuf,
        /// B (two inputs), or the vector V (three inputs).
        #[arg(value_name = "B|V")]
        second: PathBuf,
        /// A, for the separable form conv2(U, V, A).
        #[arg(value_name = "A")]
        third: Option<PathBuf>,
        /// The part of the full convolution returned.
        #[arg(long, value_enum, ignore_case = true, default_value_t = ShapeArg::Full)]
        shape: ShapeArg,
        /// Output .npy.
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
    },
    /// imfilter(A, H, boundary, size, mode).
    Imfilter {
        a: PathBuf,
        h: PathBuf,
        /// zero | symmetric | replicate | circular | a number X.
        #[arg(long, default_value = "zero", value_parser = parse_boundary, allow_negative_numbers = true)]
        boundary: Boundary,
        #[arg(long, value_enum, ignore_case = true, default_value_t = SizeArg::Same)]
        size: SizeArg,
        #[arg(long, value_enum, ignore_case = true, default_value_t = ModeArg::Corr)]
        mode: ModeArg,
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
    },
    /// padarray(A, [R C], padval, direction).
    ///
    /// Adds R rows and C columns before and after A (--direction both, MATLAB's default),
    /// only before (pre) or only after (post), filled by --method: a number (zero: 0, MATLAB's
    /// default), symmetric (mirror, border element repeated), replicate (border element
    /// repeated) or circular (periodic). padarray([1 2 3], [0 2], ...) is X X 1 2 3 X X,
    /// 2 1 1 2 3 3 2, 1 1 1 2 3 3 3 and 2 3 1 2 3 1 2.
    Padarray {
        /// The array (.npy, or .png read as gray).
        a: PathBuf,
        /// Rows and columns to add on each padded side (MATLAB's padsize [R C]).
        #[arg(long, num_args = 2, value_names = ["R", "C"], required = true)]
        pad: Vec<usize>,
        /// zero | symmetric | replicate | circular | a number X (MATLAB's padval).
        #[arg(long, default_value = "zero", value_parser = parse_boundary, allow_negative_numbers = true)]
        method: Boundary,
        /// Which sides are padded.
        #[arg(long, value_enum, ignore_case = true, default_value_t = PadDirectionArg::Both)]
        direction: PadDirectionArg,
        /// Output .npy.
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
    },
    /// fspecial(type, ...), MATLAB defaults for parameters not given.
    Fspecial {
        /// average | disk | gaussian | laplacian | log | motion | prewitt | sobel | unsharp.
        kind: String,
        #[command(flatten)]
        flags: KernelFlags,
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
    },
    /// imgradient(A, method), or imgradient(Gx, Gy): magnitude and direction (degrees).
    ///
    /// Magnitude hypot(Gx, Gy); direction atan2(-Gy, Gx) in degrees, counter-clockwise with y
    /// up, in (-180, 180]. From an image A, Gx and Gy are imgradientxy(A, method); with --gx
    /// and --gy instead of A, the given gradients (x to the right, y downwards).
    Imgradient {
        /// The image (.npy, or .png read as gray); not with --gx, --gy.
        #[arg(required_unless_present = "gx", conflicts_with = "gx")]
        a: Option<PathBuf>,
        /// The gradient operator, as for imgradientxy; not with --gx, --gy.
        #[arg(long, value_enum, ignore_case = true, default_value_t = GradientArg::Sobel, conflicts_with = "gx")]
        method: GradientArg,
        /// Gx (.npy), with --gy: MATLAB's imgradient(Gx, Gy).
        #[arg(long, requires = "gy")]
        gx: Option<PathBuf>,
        /// Gy (.npy), the shape of Gx.
        #[arg(long, requires = "gx")]
        gy: Option<PathBuf>,
        /// Magnitude output.
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
        /// Direction output (degrees, counter-clockwise, y up).
        #[arg(long)]
        direction: PathBuf,
    },
    /// imgradientxy(A, method): the directional gradients Gx (x to the right) and Gy (y down).
    Imgradientxy {
        /// The image (.npy, or .png read as gray).
        a: PathBuf,
        /// The gradient operator.
        #[arg(long, value_enum, ignore_case = true, default_value_t = GradientArg::Sobel)]
        method: GradientArg,
        /// Gx output (.npy).
        #[arg(long)]
        gx: PathBuf,
        /// Gy output (.npy).
        #[arg(long)]
        gy: PathBuf,
    },
    /// edge(A, method, threshold, direction, sigma); prints the threshold used.
    ///
    /// --direction, --nothinning, --gv and --gh apply to sobel, prewitt and roberts only.
    Edge {
        a: PathBuf,
        /// sobel | prewitt | roberts | log | zerocross | canny.
        #[arg(long, default_value = "sobel")]
        method: EdgeMethod,
        /// T, or LOW,HIGH for canny.
        #[arg(long, value_parser = parse_threshold, allow_negative_numbers = true)]
        threshold: Option<Threshold>,
        /// both | horizontal | vertical: the edges detected (horizontal edges from the
        /// vertical derivative only, vertical edges from the horizontal one; roberts:
        /// horizontal = the 135° response, vertical = the 45° one).
        #[arg(long, default_value = "both")]
        direction: Direction,
        /// MATLAB's 'nothinning': every pixel above the threshold, not only the local maxima.
        #[arg(long)]
        nothinning: bool,
        #[arg(long, allow_negative_numbers = true)]
        sigma: Option<f64>,
        /// Edge map output (.npy, bool).
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
        /// Also write the threshold used (threshOut) as JSON: {"format":
        /// "npar-edge-thresholds", "version": 1, "thresholds": {"<method>": [t]}} ([low,
        /// high] for canny), as in edge_thresholds.json.
        #[arg(long)]
        threshold_out: Option<PathBuf>,
        /// Also write Gv, MATLAB's third output (.npy): the image correlated with x_mask,
        /// 'replicate': sobel [1 0 -1; 2 0 -2; 1 0 -1]/8 and prewitt [1 0 -1]/6 in each row
        /// (positive where the image darkens to the right), roberts [1 0; 0 -1]/2 (45°).
        #[arg(long)]
        gv: Option<PathBuf>,
        /// Also write Gh, MATLAB's fourth output (.npy): the image correlated with y_mask,
        /// 'replicate': sobel and prewitt the transpose of x_mask (positive where the image
        /// darkens downwards), roberts [0 1; -1 0]/2 (135°).
        #[arg(long)]
        gh: Option<PathBuf>,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum ShapeArg {
    Full,
    Same,
    Valid,
}

#[derive(Clone, Copy, ValueEnum)]
enum SizeArg {
    Same,
    Full,
}

#[derive(Clone, Copy, ValueEnum)]
enum ModeArg {
    Corr,
    Conv,
}

#[derive(Clone, Copy, ValueEnum)]
enum GradientArg {
    /// imfilter with [-1 0 1; -2 0 2; -1 0 1] (Gx) and its transpose (Gy), 'replicate'.
    Sobel,
    /// imfilter with [-1 0 1; -1 0 1; -1 0 1] (Gx) and its transpose (Gy), 'replicate'.
    Prewitt,
    /// (I(x+1) - I(x-1)) / 2, one-sided differences on the first and last column / row.
    Central,
    /// I(x+1) - I(x), 0 in the last column (Gx) / row (Gy).
    Intermediate,
}

impl From<GradientArg> for GradientMethod {
    fn from(m: GradientArg) -> Self {
        match m {
            GradientArg::Sobel => GradientMethod::Sobel,
            GradientArg::Prewitt => GradientMethod::Prewitt,
            GradientArg::Central => GradientMethod::Central,
            GradientArg::Intermediate => GradientMethod::Intermediate,
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum PadDirectionArg {
    /// Before the first and after the last row / column.
    Both,
    /// Before the first only.
    Pre,
    /// After the last only.
    Post,
}

/// MATLAB's boundary option, ignoring case (`'Symmetric'` works in MATLAB too).
fn parse_boundary(s: &str) -> Result<Boundary, String> {
    match s.to_ascii_lowercase().as_str() {
        "zero" => Ok(Boundary::Zero),
        "symmetric" => Ok(Boundary::Symmetric),
        "replicate" => Ok(Boundary::Replicate),
        "circular" => Ok(Boundary::Circular),
        x => x
            .parse::<f64>()
            .map(Boundary::Constant)
            .map_err(|_| format!("'{x}' is not zero, symmetric, replicate, circular or a number")),
    }
}

fn parse_hsize(s: &str) -> Result<(usize, usize), String> {
    let parts: Vec<&str> = s.split(',').collect();
    let num = |p: &str| {
        p.trim()
            .parse::<usize>()
            .map_err(|_| format!("'{p}' is not a whole number"))
    };
    match parts.as_slice() {
        [r] => num(r).map(|r| (r, r)),
        [r, c] => Ok((num(r)?, num(c)?)),
        _ => Err(format!("'{s}' is not R or R,C")),
    }
}

fn parse_threshold(s: &str) -> Result<Threshold, String> {
    let num = |p: &str| {
        p.trim()
            .parse::<f64>()
            .map_err(|_| format!("'{p}' is not a number"))
    };
    match s.split(',').collect::<Vec<_>>().as_slice() {
        [t] => Ok(Threshold::Single(num(t)?)),
        [lo, hi] => Ok(Threshold::Pair(num(lo)?, num(hi)?)),
        _ => Err(format!("'{s}' is not T or LOW,HIGH")),
    }
}

fn main() -> ExitCode {
    npar_ref::heap::keep();
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(message) => {
            eprintln!("npar-ref: error: {message}");
            ExitCode::from(2)
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode, String> {
    match cli.command {
        Command::Filters(cmd) => filters_command(cmd)?,
        Command::All { input, out } => run_all(input.as_deref(), &out)?,
        Command::Halftone(cmd) => halftone_command(cmd)?,
        Command::Lines(cmd) => lines_command(cmd)?,
        Command::Pixelart(cmd) => pixelart_command(cmd)?,
        Command::Mosaic(cmd) => mosaic_command(cmd)?,
        Command::Impressionist(cmd) => {
            let params = cmd.params.params();
            params.validate()?;
            impressionist::run(&cmd.input, &cmd.out, &params).map_err(|e| e.to_string())?
        }
        Command::Tessellation(cmd) => tessellation_command(cmd)?,
        Command::Oil(cmd) => oil_command(cmd)?,
        Command::Fixtures {
            inputs,
            out,
            assignment,
            check,
            working_size,
        } => return fixtures_command(inputs, out, assignment, check, working_size.0),
        Command::StudentKit { out, wheel } => {
            let root = ProjectRoot::discover()?;
            let kit = npar_ref::kit::write_kit(&root, &wheel, &out).map_err(|e| e.to_string())?;
            eprintln!(
                "npar-ref: student kit written to {}: {} files, {:.1} MB",
                out.display(),
                kit.files.len(),
                kit.bytes as f64 / 1e6
            );
        }
        Command::CalibrationPhotos { out, large } => {
            let out = match out {
                Some(out) => out,
                None => ProjectRoot::discover()?.path().join("calibration/photos"),
            };
            let stems = npar_ref::calibration::photos::write_synthetic(&out, large)
                .map_err(|e| e.to_string())?;
            eprintln!("wrote {} photos into {}", stems.len(), out.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn filters_command(cmd: FiltersCommand) -> Result<(), String> {
    let write =
        |path: &Path, a: &ndarray::Array2<f64>| npy::write_f64(path, a).map_err(|e| e.to_string());
    let read = |path: &Path| read_matrix(path).map_err(|e| e.to_string());
    let Some(tool) = cmd.tool else {
        let (Some(input), Some(out)) = (cmd.input, cmd.out) else {
            return Err("filters needs --input IMG --out DIR, or a tool (conv2, imfilter, padarray, fspecial, imgradient, imgradientxy, edge)".into());
        };
        let mut parameters = manifest_parameters(Assignment::Filters)?;
        if let Some(k) = cmd.kernel {
            let kernel = read(&k)?;
            let rows: Vec<toml::Value> = kernel
                .rows()
                .into_iter()
                .map(|r| toml::Value::Array(r.iter().map(|&v| toml::Value::Float(v)).collect()))
                .collect();
            parameters.insert("kernel".into(), toml::Value::Array(rows));
        }
        return assignment::run(Assignment::Filters, &input, &out, &parameters)
            .map_err(|e| e.to_string());
    };
    match tool {
        FilterTool::Conv2 {
            first,
            second,
            third,
            shape,
            output,
        } => {
            let shape = match shape {
                ShapeArg::Full => Shape::Full,
                ShapeArg::Same => Shape::Same,
                ShapeArg::Valid => Shape::Valid,
            };
            let c = match third {
                None => filters::conv2(read(&first)?.view(), read(&second)?.view(), shape),
                Some(a) => filters::conv2_separable(
                    read_vector(&first)?.view(),
                    read_vector(&second)?.view(),
                    read(&a)?.view(),
                    shape,
                ),
            };
            write(&output, &c)
        }
        FilterTool::Imfilter {
            a,
            h,
            boundary,
            size,
            mode,
            output,
        } => {
            let opts = ImfilterOptions {
                boundary,
                size: match size {
                    SizeArg::Same => OutputSize::Same,
                    SizeArg::Full => OutputSize::Full,
                },
                mode: match mode {
                    ModeArg::Corr => FilterMode::Corr,
                    ModeArg::Conv => FilterMode::Conv,
                },
            };
            write(
                &output,
                &filters::imfilter(read(&a)?.view(), read(&h)?.view(), &opts),
            )
        }
        FilterTool::Padarray {
            a,
            pad,
            method,
            direction,
            output,
        } => {
            let direction = match direction {
                PadDirectionArg::Both => PadDirection::Both,
                PadDirectionArg::Pre => PadDirection::Pre,
                PadDirectionArg::Post => PadDirection::Post,
            };
            write(
                &output,
                &filters::padarray(read(&a)?.view(), (pad[0], pad[1]), method, direction),
            )
        }
        FilterTool::Fspecial {
            kind,
            flags,
            output,
        } => {
            let kernel = kernel_from_flags(&kind, flags)?;
            write(
                &output,
                &filters::fspecial(&kernel).map_err(|e| e.to_string())?,
            )
        }
        FilterTool::Imgradient {
            a,
            method,
            gx,
            gy,
            output,
            direction,
        } => {
            let (mag, dir) = match (a, gx, gy) {
                (Some(a), _, _) => filters::imgradient(read(&a)?.view(), method.into()),
                (None, Some(gx), Some(gy)) => {
                    let (gx, gy) = (read(&gx)?, read(&gy)?);
                    if gx.dim() != gy.dim() {
                        return Err(format!(
                            "imgradient(Gx, Gy): --gx is {}×{} but --gy is {}×{}",
                            gx.nrows(),
                            gx.ncols(),
                            gy.nrows(),
                            gy.ncols()
                        ));
                    }
                    filters::imgradient_from_xy(gx.view(), gy.view())
                }
                _ => return Err("imgradient needs A, or --gx and --gy".into()),
            };
            write(&output, &mag)?;
            write(&direction, &dir)
        }
        FilterTool::Imgradientxy { a, method, gx, gy } => {
            let (x, y) = filters::imgradientxy(read(&a)?.view(), method.into());
            write(&gx, &x)?;
            write(&gy, &y)
        }
        FilterTool::Edge {
            a,
            method,
            threshold,
            direction,
            nothinning,
            sigma,
            output,
            threshold_out,
            gv,
            gh,
        } => {
            let opts = EdgeOptions {
                threshold,
                sigma,
                direction,
                thinning: if nothinning {
                    Thinning::Off
                } else {
                    Thinning::On
                },
                ..Default::default()
            };
            let result = edge::edge(read(&a)?.view(), method, &opts)
                .map_err(|e| format!("{}: {e}", a.display()))?;
            if (gv.is_some() || gh.is_some()) && result.gradients.is_none() {
                return Err(format!(
                    "--gv and --gh are outputs of sobel, prewitt and roberts, not of {method}"
                ));
            }
            npy::write_bool(&output, &result.map).map_err(|e| e.to_string())?;
            if let Some((bx, by)) = result.gradients {
                for (path, g) in [(gv, bx), (gh, by)] {
                    if let Some(path) = path {
                        write(&path, &g)?;
                    }
                }
            }
            if let Some(path) = threshold_out {
                let thresholds = EdgeThresholds {
                    thresholds: [(method.to_string(), EdgeThresholds::values(result.threshold))]
                        .into(),
                };
                formats::json::write(&path, EdgeThresholds::FORMAT, &thresholds)
                    .map_err(|e| e.to_string())?;
            }
            match result.threshold {
                Threshold::Single(t) => println!("threshold {t}"),
                Threshold::Pair(lo, hi) => println!("threshold {lo} {hi}"),
            }
            Ok(())
        }
    }
}

/// The optional `fspecial` flags; MATLAB's defaults for those not given.
#[derive(Args)]
struct KernelFlags {
    /// R or R,C.
    #[arg(long, value_parser = parse_hsize)]
    hsize: Option<(usize, usize)>,
    #[arg(long, allow_negative_numbers = true)]
    sigma: Option<f64>,
    #[arg(long, allow_negative_numbers = true)]
    radius: Option<f64>,
    #[arg(long, allow_negative_numbers = true)]
    alpha: Option<f64>,
    #[arg(long, allow_negative_numbers = true)]
    len: Option<f64>,
    /// Degrees, counter-clockwise (negative: clockwise).
    #[arg(long, allow_negative_numbers = true)]
    theta: Option<f64>,
}

/// MATLAB's defaults for the kernel `name`, overridden by the flags given; a flag that does not
/// apply to the kernel is refused.
fn kernel_from_flags(name: &str, f: KernelFlags) -> Result<Kernel, String> {
    let mut kernel = Kernel::default_for(name).map_err(|e| e.to_string())?;
    let mut used: Vec<&str> = Vec::new();
    let set = |flag: &'static str, value: &mut f64, given: Option<f64>| {
        if let Some(v) = given {
            *value = v;
            Some(flag)
        } else {
            None
        }
    };
    let hsize_of = |hsize: &mut (usize, usize)| {
        f.hsize.map(|h| {
            *hsize = h;
            "hsize"
        })
    };
    let applied: Vec<Option<&str>> = match &mut kernel {
        Kernel::Average { hsize } => vec![hsize_of(hsize)],
        Kernel::Disk { radius } => vec![set("radius", radius, f.radius)],
        Kernel::Gaussian { hsize, sigma } | Kernel::Log { hsize, sigma } => {
            vec![hsize_of(hsize), set("sigma", sigma, f.sigma)]
        }
        Kernel::Laplacian { alpha } | Kernel::Unsharp { alpha } => {
            vec![set("alpha", alpha, f.alpha)]
        }
        Kernel::Motion { len, theta_deg } => {
            vec![set("len", len, f.len), set("theta", theta_deg, f.theta)]
        }
        Kernel::Prewitt | Kernel::Sobel => vec![],
    };
    used.extend(applied.into_iter().flatten());
    let given = [
        ("hsize", f.hsize.is_some()),
        ("sigma", f.sigma.is_some()),
        ("radius", f.radius.is_some()),
        ("alpha", f.alpha.is_some()),
        ("len", f.len.is_some()),
        ("theta", f.theta.is_some()),
    ];
    match given.iter().find(|(flag, on)| *on && !used.contains(flag)) {
        Some((flag, _)) => Err(format!("--{flag} does not apply to fspecial {name}")),
        None => Ok(kernel),
    }
}

/// A matrix argument: a `.png` is read as gray (MATLAB's `rgb2gray` of the 8-bit channels), anything else as a
/// 2-D `.npy` array.
fn read_matrix(path: &Path) -> Result<ndarray::Array2<f64>, formats::FileError> {
    let is_png = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if is_png {
        formats::png::read_gray(path)
    } else {
        npy::read_f64_2d(path)
    }
}

/// A vector argument: a 1-D `.npy` array `(N,)`, or a 2-D one with one row or one column.
fn read_vector(path: &Path) -> Result<ndarray::Array1<f64>, String> {
    let array = npy::read(path).map_err(|e| e.to_string())?;
    match array.shape.as_slice() {
        [_] | [1, _] | [_, 1] => Ok(ndarray::Array1::from_vec(array.data)),
        _ => Err(formats::FileError::new(
            path,
            format!(
                "expected a vector (N,), (1, N) or (N, 1), found shape {}",
                array.shape_string()
            ),
        )
        .to_string()),
    }
}

fn halftone_command(cmd: HalftoneCommand) -> Result<(), String> {
    let params = HalftoneParams {
        depth: cmd.depth,
        dot_radius: cmd.dot_radius,
        line_width: cmd.line_width,
        inset: cmd.inset,
    };
    params.validate()?;
    let tour = match &cmd.tour {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
            let n = 1usize << params.depth;
            Some(tsp::parse_tour(&text, n).map_err(|e| format!("{}: {e}", path.display()))?)
        }
        None => None,
    };
    halftone::run_with_tour(&cmd.input, &cmd.out, &params, tour.as_deref())
        .map_err(|e| e.to_string())
}

fn lines_command(cmd: LinesCommand) -> Result<(), String> {
    let params = LinesParams {
        etf: EtfParams {
            radius: cmd.etf_radius,
            eta: cmd.eta,
            iterations: cmd.etf_iterations,
        },
        fdog: FdogParams {
            sigma_m: cmd.sigma_m,
            sigma_c: cmd.sigma_c,
            rho: cmd.rho,
            tau: cmd.tau,
            iterations: cmd.fdog_iterations,
        },
        lic_length: cmd.lic_length,
        seed: cmd.seed,
    };
    params.validate()?;
    line_drawing::run(&cmd.input, &cmd.out, &params).map_err(|e| e.to_string())
}

fn mosaic_command(cmd: MosaicCommand) -> Result<(), String> {
    let initial = cmd
        .initial
        .as_deref()
        .map(stipple::read_points)
        .transpose()
        .map_err(|e| e.to_string())?;
    let sites = match (cmd.sites, &initial) {
        (Some(n), Some(points)) if n != points.len() => {
            return Err(format!(
                "--sites {n} but --initial holds {} points",
                points.len()
            ))
        }
        (Some(n), _) => n,
        (None, Some(points)) => points.len(),
        (None, None) => StippleParams::default().sites,
    };
    let params = StippleParams {
        sites,
        epsilon: cmd.epsilon,
        max_iterations: cmd.max_iterations,
        dot_radius: cmd.dot_radius,
        seed: cmd.seed,
    };
    params.validate()?;
    stipple::run_with_initial(&cmd.input, &cmd.out, &params, initial.as_deref())
        .map_err(|e| e.to_string())
}

fn tessellation_command(cmd: TessellationCommand) -> Result<(), String> {
    let params = TessellationParams {
        field: match cmd.field {
            FieldArg::Etf => FieldChoice::Etf,
            FieldArg::Lorentz => FieldChoice::Lorentz,
            FieldArg::Both => FieldChoice::Both,
        },
        seed_layout: match cmd.seed_layout {
            LayoutArg::Halftone => SeedLayout::Halftone,
            LayoutArg::Grid => SeedLayout::Grid,
        },
        seed_depth: cmd.seed_depth,
        grid_spacing: cmd.grid_spacing,
        step: cmd.step,
        max_steps: cmd.max_steps,
        charge_scale: cmd.charge_scale,
        seed: cmd.seed,
        ..Default::default()
    };
    params.validate()?;
    let given = Intermediates {
        etf: cmd.etf.as_deref(),
        seeds: cmd.seeds.as_deref(),
    };
    tessellation::run_with(&cmd.input, &cmd.out, &params, given).map_err(|e| e.to_string())
}

fn pixelart_command(cmd: PixelartCommand) -> Result<(), String> {
    let params = PixelartParams {
        width: cmd.width,
        height: cmd.height,
        colors: cmd.colors,
        also: cmd.also.into_iter().flatten().collect(),
        m: cmd.m,
        alpha: cmd.alpha,
        t_final: cmd.t_final,
        epsilon_palette: cmd.epsilon_palette,
        epsilon_cluster: cmd.epsilon_cluster,
        perturbation: cmd.perturbation,
        smooth_position: cmd.smooth_position,
        sigma_color: cmd.sigma_color,
        sigma_position: cmd.sigma_position,
        saturation: cmd.saturation,
        max_iterations: cmd.max_iterations,
    };
    params.validate()?;
    pixelart::run(&cmd.input, &cmd.out, &params).map_err(|e| e.to_string())
}

fn manifest_parameters(a: Assignment) -> Result<toml::Table, String> {
    let root = ProjectRoot::discover()?;
    Ok(assignment::Manifest::load(&root, a)
        .map_err(|e| e.to_string())?
        .parameters)
}

fn run_all(input: Option<&Path>, out: &Path) -> Result<(), String> {
    let root = ProjectRoot::discover()?;
    for a in Assignment::ALL {
        let manifest = assignment::Manifest::load(&root, a).map_err(|e| e.to_string())?;
        let inputs: Vec<PathBuf> = match input {
            Some(p) => vec![p.to_path_buf()],
            None => manifest
                .fixtures
                .inputs
                .iter()
                .map(|stem| {
                    root.fixtures_dir()
                        .join("inputs")
                        .join(format!("{stem}.png"))
                })
                .collect(),
        };
        for photo in inputs {
            let stem = photo
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let dir = out.join(a.folder()).join(&stem);
            assignment::run(a, &photo, &dir, &manifest.parameters).map_err(|e| e.to_string())?;
            println!("{} {}", a.folder(), dir.display());
        }
    }
    Ok(())
}

fn fixtures_command(
    inputs: Option<PathBuf>,
    out: Option<PathBuf>,
    only: Option<Assignment>,
    check: bool,
    working_size: Option<u32>,
) -> Result<ExitCode, String> {
    let root = ProjectRoot::discover()?;
    let opts = FixtureOptions {
        inputs,
        out: out.unwrap_or_else(|| root.fixtures_dir()),
        only,
        working_size,
    };
    let total = fixtures::plan(&root, &opts)
        .map_err(|e| e.to_string())?
        .len();
    let bar = ProgressBar::new(total as u64).with_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let tick = |job: &fixtures::FixtureJob| {
        bar.set_message(format!("{}", job.out.display()));
        bar.inc(1);
    };
    if check {
        let differences = fixtures::check(&root, &opts, &tick).map_err(|e| e.to_string())?;
        bar.finish_and_clear();
        if differences.is_empty() {
            println!("fixtures are byte-identical to a fresh regeneration ({total} input runs)");
            return Ok(ExitCode::SUCCESS);
        }
        for d in &differences {
            println!("{d}");
        }
        println!("{} files differ", differences.len());
        return Ok(ExitCode::from(1));
    }
    let made = fixtures::generate(&root, &opts, &tick).map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    for (photo, (_, record)) in made.photos.iter().filter(|(_, (_, r))| r.resized) {
        let ([w, h], [sw, sh]) = (record.original_size, record.working_size);
        println!(
            "resized {} from {w}×{h} to {sw}×{sh} (the working size; recorded in params.json)",
            photo.display()
        );
    }
    println!(
        "wrote {} fixture folders under {}",
        made.jobs.len(),
        opts.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
