use cosim_runner::sweep::native::{run_native, NativeSetup};
use flexlink_model::ArmModel;
use tsmc_control::Law;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let law = match args[1].as_str() { "0" => Law::Collocated, "2" => Law::TipRate, _ => Law::Paper };
    let h: f64 = args[2].parse().unwrap();
    let stop: f64 = args[3].parse().unwrap();
    let beta_s: f64 = args.get(4).map(|a| a.parse().unwrap()).unwrap_or(0.0);
    let loaded = args.get(5).map(|a| a == "loaded").unwrap_or(false);
    let gamma: f64 = args.get(6).map(|a| a.parse().unwrap()).unwrap_or(1.0);
    let mut setup = NativeSetup::default();
    setup.controller.law = law;
    setup.controller.gamma = gamma;
    setup.arm.beta_s = beta_s;
    if loaded { setup.arm.length = 0.242; setup.arm.m_p = 0.1 * 0.7597 * 0.242; }
    let arm = ArmModel::new(&setup.arm).unwrap();
    let steps = (stop / h).round() as u64;
    let window = (0.25 / h) as u64;
    let mut wmax = 0.0f64; let mut emax = 0.0f64; let mut ew = 0.0f64; let mut wtip_after=0.0f64; let mut ewin=0.0f64; let mut bandmax=0.0f64;
    let mut incr=0u64; let mut vprev=f64::NAN; let mut sprev=f64::NAN; let mut bandprev=0.0;
    run_native(&setup, h, steps, |k, x, out| {
        let t = k as f64 * h;
        let el = arm.elastic_energy(x);
        ew = ew.max(el);
        if t >= 1.0 { emax = emax.max(out.e.abs()); wtip_after = wtip_after.max(x.q[0].abs()); }
        wmax = wmax.max(x.q[0].abs());
        bandmax = bandmax.max(out.band);
        if sprev.abs() > bandprev && out.v > vprev * (1.0+1e-12) { incr += 1; }
        vprev = out.v; sprev = out.s; bandprev = out.band;
        if k % window == 0 && k > 0 {
            if (k / window) % ((stop/0.25/20.0).max(1.0) as u64) == 0 {
                println!("t={t:8.2} Emax_window={ew:.3e} |e|={:.3e} s={:.3e} u={:.3e} band={:.2e} krob={:.2e}", out.e.abs(), out.s, out.u, out.band, out.k_robust);
            }
            ewin = ew; ew = 0.0;
        }
    }).unwrap();
    let _ = ewin;
    println!("max|e| after 1s = {emax:.3e}, max|w_tip| after 1 s = {wtip_after:.3e}, max|w| {wmax:.3e}, V increases outside band {incr}, max band {bandmax:.2e}");
}
