/* test_sim_detector.c — the sim-detector model: dark readings (mean = dark offset,
 * variance = floor²) on two ranges, the 1/n variance reduction of longer integrations,
 * shot noise on a lit sample, auto-range choice and its RANGED flag, saturation clipping,
 * the shadow cone, read() timing, stream timing (t = k/rate, cap, leftovers kept, drain
 * after stop) and readings that follow the axes through a change of motion. */
#include "simtest.h"

typedef struct stats {
    double n, sum, sum2;
} stats;

static void add(stats *s, double v)
{
    s->n++;
    s->sum += v;
    s->sum2 += v * v;
}
static double mean(const stats *s)
{
    return s->sum / s->n;
}
static double var(const stats *s)
{
    double m = mean(s);
    return (s->sum2 - s->n * m * m) / (s->n - 1);
}

/* BSDF with the value *ctx per unit |cos θo|: the signal is *ctx exactly. */
static double flat_signal(void *ctx, const gn_angles *a)
{
    return *(const double *)ctx / fabs(cos(a->theta_o * M_PI / 180));
}

/* BSDF making the noise-free reading θo in degrees. */
static double theta_signal(void *ctx, const gn_angles *a)
{
    (void)ctx;
    return a->theta_o / fabs(cos(a->theta_o * M_PI / 180));
}

/* n streamed readings (rate 1 kHz, 1 ms) at fixed gain g into st. */
static void stream_stats(simtest *s, int g, int n, stats *st, double integ)
{
    gn_err e;
    gn_err_clear(&e);
    gn_detector_cfg dc = {g, integ, 1000};
    CHECK(gn_detector_configure(&s->det, &dc, &e) == 0);
    CHECK(gn_detector_stream_start(&s->det, &e) == 0);
    gn_reading buf[512];
    int got = 0;
    while (got < n) {
        gn_clock_sleep_until(s->clk, gn_clock_now(s->clk) + 0.25);
        size_t k = 0;
        CHECK(gn_detector_stream_read(&s->det, buf, 512, &k, &e) == 0);
        for (size_t j = 0; j < k && got < n; j++, got++) {
            add(st, buf[j].value);
            CHECK(buf[j].gain == g && isnan(buf[j].ax[0]) && isnan(buf[j].monitor));
        }
    }
    CHECK(gn_detector_stream_stop(&s->det, &e) == 0);
    CHECK_MSG(e.code == 0, "%s", e.msg);
}

static void test_noise(void)
{
    simtest s;
    st_init(&s, NULL, 1);
    const gn_sim_detector_cfg *dc = &gn_sim_world_config(s.w)->det;
    gn_err e;
    gn_err_clear(&e);
    /* Dark: shutter closed. */
    for (int g = 3; g <= 5; g += 2) {
        stats st = {0};
        stream_stats(&s, g, 20000, &st, 1e-3);
        double sd = dc->noise_floor[g];
        CHECK_NEAR(mean(&st), dc->dark_offset, 0, 4 * sd / sqrt(st.n));
        CHECK_NEAR(var(&st), sd * sd, 0.05, 0);
    }
    /* Integration over 10 ms averages 10 samples: variance / 10. */
    stats st = {0};
    gn_detector_cfg c = {3, 0.01, 1000};
    CHECK(gn_detector_configure(&s.det, &c, &e) == 0);
    for (int k = 0; k < 4000; k++) {
        gn_reading r;
        double t0 = gn_clock_now(s.clk);
        CHECK(gn_detector_read(&s.det, &r, &e) == 0);
        if (k == 0) {
            CHECK_NEAR(r.t, t0 + 0.005, 1e-12, 0);
            CHECK_NEAR(gn_clock_now(s.clk), t0 + 0.01, 1e-12, 0);
            CHECK(r.integ == 0.01 && r.flags == 0 && r.gain == 3);
        }
        add(&st, r.value);
    }
    CHECK_NEAR(var(&st), dc->noise_floor[3] * dc->noise_floor[3] / 10, 0.1, 0);
    st_free(&s);

    /* Lit sample with strong shot noise, lamp without noise or warm-up. */
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    cfg.det.shot = 1e-6;
    cfg.lamp.noise = 0;
    cfg.model.lamp.warmup_tau = 0;
    cfg.lamp.drift_per_h = 0;
    st_init(&s, &cfg, 1);
    CHECK(st_move_wait(&s, GN_AX_DET1, 30, &e) == 0);
    CHECK(gn_source_on(&s.src, 1, &e) == 0);
    CHECK(gn_shutter_open(&s.sh, 1, &e) == 0);
    double sig = gn_sim_signal_at(s.w, gn_clock_now(s.clk));
    CHECK_NEAR(sig, 0.5 / M_PI * cos(30 * M_PI / 180), 1e-12, 0);
    stats lit = {0};
    stream_stats(&s, 3, 20000, &lit, 1e-3);
    double v = cfg.det.noise_floor[3] * cfg.det.noise_floor[3] + cfg.det.shot * sig;
    CHECK_NEAR(mean(&lit), sig + cfg.det.dark_offset, 0, 4 * sqrt(v / lit.n));
    CHECK_NEAR(var(&lit), v, 0.05, 0);
    CHECK_MSG(e.code == 0, "%s", e.msg);

    /* Shadow cone: with the optics zone removed the head can sit in the beam. */
    st_free(&s);
    cfg.model.reach.nzones = 0;
    st_init(&s, &cfg, 1);
    CHECK(st_move_wait(&s, GN_AX_DET1, 3, &e) == 0);
    CHECK(gn_source_on(&s.src, 1, &e) == 0);
    CHECK(gn_shutter_open(&s.sh, 1, &e) == 0);
    CHECK(gn_sim_signal_at(s.w, gn_clock_now(s.clk)) == 0);
    CHECK(st_move_wait(&s, GN_AX_DET1, 7, &e) == 0);
    CHECK(gn_sim_signal_at(s.w, gn_clock_now(s.clk)) > 0.15);
    CHECK_MSG(e.code == 0, "%s", e.msg);
    st_free(&s);
}

static void test_gain(void)
{
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    cfg.lamp.noise = 0;
    cfg.model.lamp.warmup_tau = 0;
    cfg.lamp.drift_per_h = 0;
    simtest s;
    st_init(&s, &cfg, 1);
    gn_err e;
    gn_err_clear(&e);
    double level = 0;
    gn_sim_world_set_sample(s.w, flat_signal, &level);
    CHECK(st_move_wait(&s, GN_AX_DET1, 40, &e) == 0);
    CHECK(gn_source_on(&s.src, 1, &e) == 0);
    CHECK(gn_shutter_open(&s.sh, 1, &e) == 0);
    gn_detector_cfg c = {-1, 1e-3, 1000};
    CHECK(gn_detector_configure(&s.det, &c, &e) == 0);
    static const struct {
        double level;
        int gain;
        int sat;
    } cases[] = {{500, 0, 0},  {50, 1, 0},    {0.95, 2, 0}, {0.5, 3, 0},
                 {0.05, 4, 0}, {0.005, 5, 0}, {2000, 0, 1}, {1e-4, 5, 0}};
    int prev = 0;
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        level = cases[k].level;
        for (int rep = 0; rep < 2; rep++) {
            gn_reading r;
            CHECK(gn_detector_read(&s.det, &r, &e) == 0);
            CHECK_MSG(r.gain == cases[k].gain, "level %g: gain %d, want %d", level, r.gain,
                      cases[k].gain);
            CHECK(!!(r.flags & GN_READ_SATURATED) == cases[k].sat);
            int ranged = rep == 0 && cases[k].gain != prev;
            CHECK_MSG(!!(r.flags & GN_READ_RANGED) == ranged, "level %g rep %d: flags %u", level,
                      rep, r.flags);
            if (cases[k].sat)
                CHECK(r.value == cfg.model.det.full_scale[0]);
            else
                CHECK_NEAR(r.value, level + cfg.det.dark_offset, 0,
                           6 * cfg.det.noise_floor[r.gain] + 1e-9);
        }
        prev = cases[k].gain;
    }
    /* Fixed range: clipped at its full scale, flagged, never RANGED. */
    c.gain = 5;
    level = 0.1;
    CHECK(gn_detector_configure(&s.det, &c, &e) == 0);
    gn_reading r;
    CHECK(gn_detector_read(&s.det, &r, &e) == 0);
    CHECK(r.value == 0.01 && r.flags == GN_READ_SATURATED && r.gain == 5);
    gn_err_clear(&e);
    c.gain = 6;
    CHECK(gn_detector_configure(&s.det, &c, &e) == GN_ERANGE);
    CHECK_MSG(contains(e.msg, "device det (sim-detector): configure: gain 6"), "%s", e.msg);
    st_free(&s);
}

static void test_stream(void)
{
    gn_sim_config cfg;
    gn_sim_config_default(&cfg);
    cfg.lamp.noise = 0;
    cfg.model.lamp.warmup_tau = 0;
    cfg.lamp.drift_per_h = 0;
    cfg.det.dark_offset = 0;
    cfg.det.shot = 0;
    for (int g = 0; g < cfg.model.det.ngains; g++)
        cfg.det.noise_floor[g] = 0;
    simtest s;
    st_init(&s, &cfg, 1);
    gn_sim_world_set_sample(s.w, theta_signal, NULL);
    gn_err e;
    gn_err_clear(&e);
    CHECK(st_move_wait(&s, GN_AX_DET1, 30, &e) == 0);
    CHECK(gn_source_on(&s.src, 1, &e) == 0);
    CHECK(gn_shutter_open(&s.sh, 1, &e) == 0);
    gn_detector_cfg c = {0, 1e-3, 1000};
    CHECK(gn_detector_configure(&s.det, &c, &e) == 0);
    double t_start = gn_clock_now(s.clk) + 0.0005;
    gn_clock_sleep_until(s.clk, t_start);
    int64_t k0 = (int64_t)ceil(t_start * 1000);
    CHECK(gn_detector_stream_start(&s.det, &e) == 0);
    gn_reading buf[64];
    size_t n = 99;
    CHECK(gn_detector_stream_read(&s.det, buf, 64, &n, &e) == 0);
    CHECK(n == 0);
    gn_clock_sleep_until(s.clk, (double)(k0 + 9) / 1000); /* readings k0..k0+9 are due */
    size_t total = 0;
    for (int call = 0; call < 4; call++) {
        CHECK(gn_detector_stream_read(&s.det, buf, 4, &n, &e) == 0);
        static const size_t want[4] = {4, 4, 2, 0};
        CHECK_MSG(n == want[call], "call %d: %zu readings", call, n);
        for (size_t j = 0; j < n; j++, total++) {
            CHECK(buf[j].t == (double)(k0 + (int64_t)total) / 1000);
            CHECK_NEAR(buf[j].value, 30, 1e-12, 0);
        }
    }
    CHECK(gn_detector_configure(&s.det, &c, &e) == GN_ESTATE);
    CHECK(gn_detector_read(&s.det, buf, &e) == GN_ESTATE);
    gn_err_clear(&e);

    /* The axis moves 30 → 90 during the stream and is stopped halfway; the readings taken
     * before the stop follow the planned trapezoid, the later ones the deceleration. */
    double t0 = gn_clock_now(s.clk);
    CHECK(gn_axis_move(&s.ax[GN_AX_DET1], 90, &e) == 0);
    double t_stop = t0 + 0.2;
    gn_clock_sleep_until(s.clk, t_stop);
    /* trapezoid 60° at 200/2000: ta 0.1, cruise to 0.3; at 0.2 pos 30 + 10 + 20 = 60 */
    CHECK(gn_axis_stop(&s.ax[GN_AX_DET1], &e) == 0);
    gn_clock_sleep_until(s.clk, t_stop + 0.3);
    CHECK(gn_detector_stream_stop(&s.det, &e) == 0);
    gn_clock_sleep_until(s.clk, t_stop + 1); /* nothing after the stop */
    double worst = 0, last_t = 0;
    size_t count = 0;
    for (;;) {
        CHECK(gn_detector_stream_read(&s.det, buf, 64, &n, &e) == 0);
        if (n == 0)
            break;
        for (size_t j = 0; j < n; j++, count++) {
            double t = buf[j].t, tau = t - t0, ref;
            if (t <= t0)
                ref = 30;
            else if (tau < 0.1)
                ref = 30 + 1000 * tau * tau;
            else if (t <= t_stop)
                ref = 40 + 200 * (tau - 0.1);
            else if (t < t_stop + 0.1)
                ref = 60 + 200 * (t - t_stop) - 1000 * (t - t_stop) * (t - t_stop);
            else
                ref = 70;
            worst = fmax(worst, fabs(buf[j].value - ref));
            last_t = t;
        }
    }
    CHECK_MSG(worst < 1e-9, "reading vs axis path: %g deg", worst);
    CHECK(last_t <= t_stop + 0.3 && last_t > t_stop + 0.299);
    CHECK(count > 400);
    CHECK_MSG(e.code == 0, "%s", e.msg);
    st_free(&s);
}

int main(void)
{
    test_noise();
    test_gain();
    test_stream();
    return check_done("test_sim_detector");
}
