/* animcurve's C ABI from C: hand-calculated values, the refusals and their messages,
 * players, events, compiled playback and blending, threads.
 *
 *   test_capi TESTDATA_DIR          run the checks (exit status: failures)
 *   test_capi dump FILE T1 T2 ...   print each channel's value at each time, %.17g, one
 *                                   line a time (then "|" and each rotation track's
 *                                   w x y z): what tests/embedding compares with the CLI
 *                                   and the npm package, bit for bit.
 */
#include "animcurve.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures = 0;

#define CHECK(cond, ...)                                                            \
    do {                                                                            \
        if (!(cond)) {                                                              \
            failures++;                                                             \
            fprintf(stderr, "FAILED %s:%d: %s: ", __FILE__, __LINE__, #cond);       \
            fprintf(stderr, __VA_ARGS__);                                           \
            fprintf(stderr, "\n");                                                  \
        }                                                                           \
    } while (0)

/* A call that must succeed; on failure, its message. */
#define OK(call)                                                                    \
    do {                                                                            \
        ac_status s_ = (call);                                                      \
        CHECK(s_ == AC_OK, "status %d: %s", (int)s_, ac_last_error());              \
    } while (0)

/* A call that must fail with `status` and a message holding `words`. */
#define REFUSED(call, status, words)                                                \
    do {                                                                            \
        ac_status s_ = (call);                                                      \
        CHECK(s_ == (status), "status %d, expected %d (%s)", (int)s_, (int)(status), \
              ac_last_error());                                                     \
        CHECK(strstr(ac_last_error(), (words)) != NULL, "message '%s' lacks '%s'",  \
              ac_last_error(), (words));                                            \
    } while (0)

static double eval(const ac_channel *ch, int query, double t) {
    double v = NAN;
    OK(ac_channel_evaluate(ch, query, t, &v));
    return v;
}

#define NEAR(a, b, tol) CHECK(fabs((a) - (b)) <= (tol), "%.17g against %.17g", (double)(a), (double)(b))

/* Two keys (0, 0) and (1, 2) with the given rules on both sides. */
static ac_channel *two_keys(const char *rule) {
    ac_channel *ch = NULL;
    OK(ac_channel_new(&ch));
    OK(ac_channel_insert_key(ch, 0.0, 0.0, NULL));
    OK(ac_channel_insert_key(ch, 1.0, 2.0, NULL));
    OK(ac_channel_set_rules(ch, 0, rule, rule));
    OK(ac_channel_set_rules(ch, 1, rule, rule));
    return ch;
}

static void hermite_and_extrapolation(void) {
    /* Flat: 2 (3 s^2 - 2 s^3), slope 2 (6 s - 6 s^2). */
    ac_channel *flat = two_keys("flat");
    NEAR(eval(flat, AC_QUERY_VALUE, 0.25), 0.3125, 1e-15);
    NEAR(eval(flat, AC_QUERY_VALUE, 0.5), 1.0, 1e-15);
    NEAR(eval(flat, AC_QUERY_DERIVATIVE, 0.5), 3.0, 1e-14);
    /* Constant extrapolation holds the ends. */
    NEAR(eval(flat, AC_QUERY_VALUE, -3.0), 0.0, 0.0);
    NEAR(eval(flat, AC_QUERY_VALUE, 7.0), 2.0, 0.0);

    ac_channel *line = two_keys("linear");
    NEAR(eval(line, AC_QUERY_VALUE, 0.25), 0.5, 1e-15);
    NEAR(eval(line, AC_QUERY_DERIVATIVE, 0.75), 2.0, 1e-14);
    OK(ac_channel_set_extrapolation(line, "cycle", "cycle_offset"));
    NEAR(eval(line, AC_QUERY_VALUE, -0.75), 0.5, 1e-15); /* a copy of 0.25 */
    NEAR(eval(line, AC_QUERY_VALUE, 1.25), 2.5, 1e-14);  /* 0.25's, one period up */

    /* A jump: the later key at its time, the earlier from the left. */
    OK(ac_channel_insert_key(line, 1.0, 5.0, NULL));
    NEAR(eval(line, AC_QUERY_VALUE, 1.0), 5.0, 0.0);
    NEAR(eval(line, AC_QUERY_VALUE_LEFT, 1.0), 2.0, 0.0);
    REFUSED(ac_channel_insert_key(line, 1.0, 6.0, NULL), AC_REFUSED, "three keys at t=1");

    /* The batch and the cursor give the one-off evaluation's bits. */
    double times[5] = {-0.5, 0.1, 0.5, 0.9, 1.7}, many[5], one;
    OK(ac_channel_evaluate_many(flat, AC_QUERY_VALUE, times, 5, many));
    ac_cursor *cursor = NULL;
    OK(ac_cursor_new(&cursor));
    for (int i = 0; i < 5; i++) {
        OK(ac_channel_sample(flat, cursor, AC_QUERY_VALUE, times[i], &one));
        CHECK(one == many[i] && one == eval(flat, AC_QUERY_VALUE, times[i]), "t=%g", times[i]);
    }
    ac_cursor_free(cursor);
    ac_channel_free(flat);
    ac_channel_free(line);
}

static void weighted_handles(void) {
    /* Flat handles half the span long: x(u) = 1.5 u (1 - u) + u^3, y(u) = 6 (1 - u) u^2
     * + 2 u^3; at u = 1/4, x = 0.296875 and y = 0.3125 (hand calculation). */
    ac_channel *ch = two_keys("flat");
    double half = 0.5;
    OK(ac_channel_set_handle(ch, 0, AC_SIDE_OUT, 0.0, &half));
    OK(ac_channel_set_handle(ch, 1, AC_SIDE_IN, 0.0, &half));
    NEAR(eval(ch, AC_QUERY_VALUE, 0.296875), 0.3125, 1e-12);
    NEAR(eval(ch, AC_QUERY_VALUE, 0.5), 1.0, 1e-12);
    /* dy/dx = y'(u) / x'(u) = (12 u - 12 u^2) / (1.5 - 3 u + 3 u^2) at u = 1/4. */
    NEAR(eval(ch, AC_QUERY_DERIVATIVE, 0.296875), 2.25 / 0.9375, 1e-9);

    ac_key key;
    OK(ac_channel_key(ch, 0, &key));
    CHECK(key.has_weight_out == 1 && key.weight_out == 0.5 && key.has_weight_in == 0, "weights");
    CHECK(strcmp(key.rule_out, "fixed") == 0 && strcmp(key.rule_in, "flat") == 0, "%s %s", key.rule_in, key.rule_out);
    REFUSED(ac_channel_key(ch, 2, &key), AC_BAD_ARGUMENT, "index: expected a key index below 2, found 2");

    /* Handles that fold the curve back are shortened (keep_ratio): still a function. */
    double long_handle = 3.0;
    OK(ac_channel_set_handle(ch, 0, AC_SIDE_OUT, 0.0, &long_handle));
    double last = -1.0;
    for (int i = 0; i <= 100; i++) {
        double v = eval(ch, AC_QUERY_VALUE, i / 100.0);
        CHECK(v >= last && isfinite(v), "t=%g: %g after %g", i / 100.0, v, last);
        last = v;
    }
    REFUSED(ac_channel_set_anti_regression(ch, "shrink"), AC_BAD_ARGUMENT, "expected an anti-regression mode");
    OK(ac_channel_set_anti_regression(ch, "keep_start"));
    ac_channel_free(ch);
}

static void refusals(void) {
    double v;
    ac_channel *ch = two_keys("smooth");
    REFUSED(ac_channel_evaluate(NULL, AC_QUERY_VALUE, 0.0, &v), AC_BAD_ARGUMENT, "channel: expected a handle, found NULL");
    REFUSED(ac_channel_evaluate(ch, 7, 0.0, &v), AC_BAD_ARGUMENT, "query: expected AC_QUERY_VALUE");
    REFUSED(ac_channel_evaluate(ch, AC_QUERY_VALUE, 0.0, NULL), AC_BAD_ARGUMENT, "out: expected a pointer");
    REFUSED(ac_channel_set_rules(ch, 0, "bendy", "flat"), AC_BAD_ARGUMENT, "rule_in: expected a tangent rule");
    REFUSED(ac_channel_set_rules(ch, 0, "flat", NULL), AC_BAD_ARGUMENT, "rule_out: expected a string, found NULL");
    REFUSED(ac_channel_set_rules(ch, 9, "flat", "flat"), AC_BAD_ARGUMENT, "9");
    REFUSED(ac_channel_set_extrapolation(ch, "constant", "wrap"), AC_BAD_ARGUMENT, "after: expected an extrapolation mode");
    REFUSED(ac_channel_insert_key(ch, NAN, 1.0, NULL), AC_BAD_ARGUMENT, "must be a finite number");
    REFUSED(ac_channel_evaluate_many(ch, AC_QUERY_VALUE, NULL, 3, &v), AC_BAD_ARGUMENT, "times: expected 3 items, found NULL");
    double bad = -1.0;
    REFUSED(ac_channel_set_handle(ch, 0, AC_SIDE_OUT, 0.0, &bad), AC_BAD_ARGUMENT, "finite length of time >= 0");
    REFUSED(ac_channel_set_handle(ch, 0, 2, 0.0, NULL), AC_BAD_ARGUMENT, "side: expected AC_SIDE_IN");
    /* A refused edit changed nothing. */
    NEAR(eval(ch, AC_QUERY_VALUE, 1.0), 2.0, 0.0);
    /* No keys: zero, and no key range. */
    ac_channel *empty = NULL;
    double a, b;
    OK(ac_channel_new(&empty));
    NEAR(eval(empty, AC_QUERY_VALUE, 1.0), 0.0, 0.0);
    REFUSED(ac_channel_key_range(empty, &a, &b), AC_BAD_ARGUMENT, "no keys");
    ac_channel_free(empty);
    ac_channel_free(ch);
    /* Freeing NULL is allowed. */
    ac_channel_free(NULL);
    ac_clip_free(NULL);
    ac_player_free(NULL);
    ac_compiled_free(NULL);
    ac_cursor_free(NULL);

    ac_clip *clip = NULL;
    REFUSED(ac_clip_load("/nonexistent/walk.anim", &clip), AC_FILE, "/nonexistent/walk.anim");
    CHECK(clip == NULL, "a failed load writes nothing");
    const char junk[] = "PNG not an animation";
    REFUSED(ac_clip_from_bytes("junk.bin", (const uint8_t *)junk, sizeof junk - 1, &clip), AC_FORMAT, "junk.bin: not a file animcurve reads");
    const char broken[] = "animation {\n  range 0 1\n  numchannels 1\n  channel {\n    extrapolate constant nonsense\n";
    REFUSED(ac_clip_from_bytes("broken.anim", (const uint8_t *)broken, sizeof broken - 1, &clip), AC_FORMAT, "broken.anim:");
}

static int events_seen = 0;
static char last_event[64];

static void on_event(void *user, const char *name, double time, double position) {
    (void)time;
    (void)position;
    (*(int *)user)++;
    events_seen++;
    snprintf(last_event, sizeof last_event, "%s", name);
}

struct thread_job {
    const ac_clip *clip;
    size_t n;
    double sum;
};

static void *evaluate_in_thread(void *arg) {
    struct thread_job *job = arg;
    double values[64];
    job->sum = 0.0;
    for (int i = 0; i < 2000; i++) {
        if (ac_clip_evaluate(job->clip, i * 0.001, values, job->n, NULL, 0) != AC_OK) {
            job->sum = NAN;
            return NULL;
        }
        for (size_t c = 0; c < job->n; c++) job->sum += values[c];
    }
    return NULL;
}

/* The clip at `testdata/name` (NULL, the failure counted, when it does not load). */
static ac_clip *fixture(const char *testdata, const char *name) {
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", testdata, name);
    ac_clip *clip = NULL;
    OK(ac_clip_load(path, &clip));
    return clip;
}

static void clips_and_players(const char *testdata) {
    ac_clip *clip = fixture(testdata, "weighted.anim");
    if (clip == NULL) return;
    size_t n = 0, rotations = 9;
    double start, end;
    OK(ac_clip_channel_count(clip, &n));
    OK(ac_clip_rotation_count(clip, &rotations));
    OK(ac_clip_range(clip, &start, &end));
    CHECK(n == 1 && rotations == 0 && start == 0.0 && end == 3.0, "n=%zu rotations=%zu range %g %g", n, rotations, start, end);
    const char *name = NULL;
    OK(ac_clip_channel_name(clip, 0, &name));
    size_t index = 9;
    OK(ac_clip_index_of(clip, name, &index));
    CHECK(index == 0, "index_of(%s) = %zu", name, index);
    REFUSED(ac_clip_channel_name(clip, 1, &name), AC_BAD_ARGUMENT, "below 1, found 1");
    /* Its markers, in time order: step at 1, land at 2.5. */
    size_t markers = 0;
    OK(ac_clip_marker_count(clip, &markers));
    const char *marker = NULL;
    double marker_time = -1.0;
    OK(ac_clip_marker(clip, 1, &marker, &marker_time));
    CHECK(markers == 2 && strcmp(marker, "land") == 0 && marker_time == 2.5, "%zu markers, 1: %s at %g", markers, marker, marker_time);
    REFUSED(ac_clip_marker(clip, 2, &marker, &marker_time), AC_BAD_ARGUMENT, "index: expected a marker index below 2, found 2");
    REFUSED(ac_clip_marker(clip, 0, &marker, NULL), AC_BAD_ARGUMENT, "time");
    CHECK(strcmp(marker, "land") == 0 && marker_time == 2.5, "refused calls write nothing");

    /* The file's keys: (1, 1) with fixed slopes 0.5 and weights 0.6 / 0.2. */
    ac_channel *ch = NULL;
    OK(ac_clip_channel(clip, 0, &ch));
    ac_key key;
    OK(ac_channel_key(ch, 1, &key));
    CHECK(key.time == 1.0 && key.value == 1.0 && key.tangent_in == 0.5 && key.weight_in == 0.6 && key.weight_out == 0.2, "key 1");
    double pose[1];
    REFUSED(ac_clip_evaluate(clip, 0.5, pose, 2, NULL, 0), AC_BAD_ARGUMENT, "n_values: expected 1 items");
    for (int i = 0; i <= 30; i++) {
        OK(ac_clip_evaluate(clip, i * 0.1, pose, 1, NULL, 0));
        CHECK(pose[0] == eval(ch, AC_QUERY_VALUE, i * 0.1), "t=%g", i * 0.1);
    }

    /* A looping player: its pose is the clip's at its clip time; markers at 1 and 2.5. */
    ac_player *player = NULL;
    REFUSED(ac_player_new(clip, 1.0, "forever", &player), AC_BAD_ARGUMENT, "mode: expected a play mode");
    REFUSED(ac_player_new(clip, NAN, "loop", &player), AC_BAD_ARGUMENT, "speed: expected a finite number, found NaN");
    REFUSED(ac_clip_index_of(clip, "nope", &index), AC_BAD_ARGUMENT, "name: the clip has no scalar channel named 'nope'");
    ac_channel *missing = NULL;
    REFUSED(ac_clip_channel(clip, 99, &missing), AC_BAD_ARGUMENT, "index: expected a channel index below");
    const char *no_name = NULL;
    REFUSED(ac_clip_rotation_name(clip, 0, &no_name), AC_BAD_ARGUMENT, "index: expected a rotation track index below 0, found 0");
    OK(ac_player_new(clip, 1.0, "loop", &player));
    int mine = 0;
    size_t count = 0;
    OK(ac_player_advance_with_events(player, 0.5, on_event, &mine, &count));
    CHECK(count == 0 && mine == 0, "%zu events in 0-0.5", count);
    OK(ac_player_advance_with_events(player, 1.0, on_event, &mine, &count));
    CHECK(count == 1 && strcmp(last_event, "step") == 0, "%zu events, last %s", count, last_event);
    OK(ac_player_advance_with_events(player, 2.0, on_event, &mine, &count));
    CHECK(count == 1 && strcmp(last_event, "land") == 0 && mine == 2 && events_seen == 2, "%zu, %s", count, last_event);
    double t, expected;
    OK(ac_player_clip_time(player, &t));
    NEAR(t, 0.5, 1e-12); /* 3.5 wrapped into [0, 3) */
    OK(ac_player_pose(player, pose, 1, NULL, 0));
    OK(ac_clip_evaluate(clip, t, &expected, 1, NULL, 0));
    CHECK(pose[0] == expected, "player %.17g, clip %.17g", pose[0], expected);
    /* Root motion: one loop over the whole range adds the range's net change. */
    int64_t root[4] = {0, -1, -1, -1};
    double delta[4];
    OK(ac_player_seek(player, 0.0));
    OK(ac_player_advance_with_root(player, 3.0, root, delta));
    NEAR(delta[0], 0.25, 1e-12); /* the last key's value less the first's */
    CHECK(delta[1] == 0.0 && delta[3] == 0.0, "absent channels move 0");
    root[0] = 5;
    REFUSED(ac_player_advance_with_root(player, 0.1, root, delta), AC_BAD_ARGUMENT, "below 1 or -1, found 5");

    /* Compiled: within its 1e-5 bound of the exact values, two instances alike. */
    ac_compiled *compiled = NULL, *second = NULL;
    OK(ac_clip_compile(clip, &compiled));
    OK(ac_compiled_instance(compiled, &second));
    size_t columns = 0;
    OK(ac_compiled_columns(compiled, &columns));
    CHECK(columns == 1, "%zu columns", columns);
    float fast[1], other[1];
    for (int i = 0; i <= 300; i++) {
        double time = i * 0.01;
        OK(ac_compiled_pose(compiled, time, fast, 1));
        OK(ac_compiled_pose(second, 3.0 - time, other, 1));
        OK(ac_clip_evaluate(clip, time, &expected, 1, NULL, 0));
        NEAR(fast[0], expected, 1.2e-5);
    }
    REFUSED(ac_compiled_pose(compiled, 0.0, fast, 4), AC_BAD_ARGUMENT, "n: expected 1 items");

    /* One clip read by four threads at once: each gets the one-thread sum. */
    struct thread_job solo = {clip, n, 0.0}, jobs[4];
    evaluate_in_thread(&solo);
    pthread_t threads[4];
    for (int i = 0; i < 4; i++) {
        jobs[i] = solo;
        pthread_create(&threads[i], NULL, evaluate_in_thread, &jobs[i]);
    }
    for (int i = 0; i < 4; i++) {
        pthread_join(threads[i], NULL);
        CHECK(jobs[i].sum == solo.sum, "thread %d: %.17g against %.17g", i, jobs[i].sum, solo.sum);
    }

    /* A capture's channels are samples: read, not edited. */
    ac_clip *capture = fixture(testdata, "tiny.bvh");
    ac_channel *raw = NULL;
    OK(ac_clip_channel(capture, 0, &raw));
    REFUSED(ac_channel_set_value(raw, 0, 1.0), AC_BAD_ARGUMENT, "channel: this channel is raw; only keyframe channels have keys to edit");
    REFUSED(ac_channel_key_count(raw, &count), AC_BAD_ARGUMENT, "only keyframe channels have keys");
    ac_channel_free(raw);
    ac_clip_free(capture);

    /* Freed clip: the player and the compiled form keep what they need. */
    ac_clip_free(clip);
    OK(ac_player_pose(player, pose, 1, NULL, 0));
    OK(ac_compiled_pose(compiled, 1.0, fast, 1));
    ac_compiled_free(compiled);
    ac_compiled_free(second);
    ac_player_free(player);
    ac_channel_free(ch);
}

/* The compiled pose of `compiled` at `t` (columns of room in `out`). */
static void compiled_at(ac_compiled *compiled, double t, float *out, size_t columns) {
    OK(ac_compiled_pose(compiled, t, out, columns));
}

/* Layers blended by the formulas of docs/semantics.md, computed here from each layer's
 * own compiled pose: override `a + w (b - a)`, additive `a + w (b - r)`, a mask's factor
 * on the weight, rotations by nlerp in a's hemisphere. */
static void compiled_mixing(const char *testdata) {
    ac_clip *walker = fixture(testdata, "walker.anim");
    ac_clip *turn = fixture(testdata, "tiny_turn.anim");
    ac_clip *weighted = fixture(testdata, "weighted.anim");
    if (walker == NULL || turn == NULL || weighted == NULL) return;
    ac_compiled *walk = NULL, *walk_b = NULL, *knee = NULL, *knee_b = NULL, *other = NULL;
    OK(ac_clip_compile(walker, &walk));
    OK(ac_compiled_instance(walk, &walk_b));
    OK(ac_clip_compile(turn, &knee));
    OK(ac_compiled_instance(knee, &knee_b));
    OK(ac_clip_compile(weighted, &other));
    size_t columns = 0, layers = 9, index = 9;
    OK(ac_compiled_columns(walk, &columns));
    CHECK(columns == 51, "the walker's 51 channels, found %zu", columns);

    ac_compiled_mixer *mixer = NULL;
    OK(ac_compiled_mixer_new(walk, &mixer));
    OK(ac_compiled_mixer_add_layer(mixer, walk, "override", &index));
    CHECK(index == 0, "the first layer is 0, found %zu", index);
    OK(ac_compiled_mixer_add_layer(mixer, walk, "override", &index));
    OK(ac_compiled_mixer_layer_count(mixer, &layers));
    CHECK(index == 1 && layers == 2, "index %zu, %zu layers", index, layers);
    REFUSED(ac_compiled_mixer_add_layer(mixer, walk, "mix", NULL), AC_BAD_ARGUMENT,
            "blend: expected a blend (override, additive), found 'mix'");
    REFUSED(ac_compiled_mixer_add_layer(mixer, other, "override", NULL), AC_BAD_ARGUMENT, "clip: ");
    REFUSED(ac_compiled_mixer_set_weight(mixer, 1, 2.0), AC_BAD_ARGUMENT, "weight: ");
    REFUSED(ac_compiled_mixer_set_weight(mixer, 5, 0.5), AC_BAD_ARGUMENT, "weight: ");
    float pose[51], a[51], b[51], r[51];
    double times[2] = {0.2, 0.7};
    REFUSED(ac_compiled_mixer_pose(mixer, times, 1, pose, 51), AC_BAD_ARGUMENT, "n_times: expected 2 items");
    REFUSED(ac_compiled_mixer_pose(mixer, times, 2, pose, 50), AC_BAD_ARGUMENT, "n: expected 51 items");
    compiled_at(walk_b, 0.2, a, 51);
    compiled_at(walk_b, 0.7, b, 51);
    const double weights[3] = {0.0, 0.35, 1.0};
    for (int k = 0; k < 3; k++) {
        OK(ac_compiled_mixer_set_weight(mixer, 1, weights[k]));
        OK(ac_compiled_mixer_pose(mixer, times, 2, pose, 51));
        for (int c = 0; c < 51; c++) NEAR(pose[c], a[c] + weights[k] * (b[c] - a[c]), 2e-6 * (1 + fabs(a[c])));
    }
    /* Masked: channels 0-24 move by the weight, the rest keep layer 0's. */
    double mask[51];
    for (int c = 0; c < 51; c++) mask[c] = c < 25 ? 1.0 : 0.0;
    REFUSED(ac_compiled_mixer_set_mask(mixer, 1, mask, 50, NULL, 0), AC_BAD_ARGUMENT, "mask: ");
    OK(ac_compiled_mixer_set_mask(mixer, 1, mask, 51, NULL, 0));
    OK(ac_compiled_mixer_set_weight(mixer, 1, 0.35));
    OK(ac_compiled_mixer_pose(mixer, times, 2, pose, 51));
    for (int c = 0; c < 51; c++) NEAR(pose[c], c < 25 ? a[c] + 0.35 * (b[c] - a[c]) : a[c], 2e-6 * (1 + fabs(a[c])));
    ac_compiled_mixer_free(mixer);

    /* Additive over a base: the layer's change from its reference (its clip at 0.1). */
    OK(ac_compiled_mixer_new(walk, &mixer));
    OK(ac_compiled_mixer_add_layer(mixer, walk, "override", NULL));
    OK(ac_compiled_mixer_add_layer(mixer, walk, "additive", NULL));
    OK(ac_compiled_mixer_set_reference_time(mixer, 1, 0.1));
    OK(ac_compiled_mixer_set_weight(mixer, 1, 0.5));
    compiled_at(walk_b, 0.1, r, 51);
    OK(ac_compiled_mixer_pose(mixer, times, 2, pose, 51));
    for (int c = 0; c < 51; c++) NEAR(pose[c], a[c] + 0.5 * (b[c] - r[c]), 2e-6 * (1 + fabs(a[c]) + fabs(b[c])));
    ac_compiled_mixer_free(mixer);

    /* Rotations: the knee's quarter turn, layer 0 at 0.1 and layer 1 at 0.9, nlerped. */
    size_t turn_columns = 0;
    OK(ac_compiled_columns(knee, &turn_columns));
    CHECK(turn_columns == 3 + 2 * 4, "3 channels and 2 tracks, found %zu columns", turn_columns);
    float qa[11], qb[11], q[11];
    double turn_times[2] = {0.1, 0.9};
    compiled_at(knee_b, 0.1, qa, 11);
    compiled_at(knee_b, 0.9, qb, 11);
    OK(ac_compiled_mixer_new(knee, &mixer));
    OK(ac_compiled_mixer_add_layer(mixer, knee, "override", NULL));
    OK(ac_compiled_mixer_add_layer(mixer, knee, "override", NULL));
    OK(ac_compiled_mixer_set_weight(mixer, 1, 0.25));
    OK(ac_compiled_mixer_pose(mixer, turn_times, 2, q, 11));
    double dot = 0, mixed[4], norm = 0;
    for (int c = 7; c < 11; c++) dot += qa[c] * qb[c];
    for (int c = 0; c < 4; c++) {
        double bb = dot < 0 ? -qb[7 + c] : qb[7 + c];
        mixed[c] = qa[7 + c] + 0.25 * (bb - qa[7 + c]);
        norm += mixed[c] * mixed[c];
    }
    for (int c = 0; c < 4; c++) NEAR(q[7 + c], mixed[c] / sqrt(norm), 2e-6);
    CHECK(fabs(qa[10] - qb[10]) > 0.1, "the knee turns between the two times");
    ac_compiled_mixer_free(mixer);
    ac_compiled_mixer_free(NULL);

    ac_compiled_free(walk);
    ac_compiled_free(walk_b);
    ac_compiled_free(knee);
    ac_compiled_free(knee_b);
    ac_compiled_free(other);
    ac_clip_free(walker);
    ac_clip_free(turn);
    ac_clip_free(weighted);
}

static int dump(const char *file, int count, char **times) {
    ac_clip *clip = NULL;
    if (ac_clip_load(file, &clip) != AC_OK) {
        fprintf(stderr, "%s\n", ac_last_error());
        return 2;
    }
    size_t n = 0, r = 0;
    ac_clip_channel_count(clip, &n);
    ac_clip_rotation_count(clip, &r);
    double *values = calloc(n + 1, sizeof *values), *rotations = calloc(4 * r + 1, sizeof *rotations);
    for (int i = 0; i < count; i++) {
        double t = strtod(times[i], NULL);
        if (ac_clip_evaluate(clip, t, values, n, rotations, 4 * r) != AC_OK) {
            fprintf(stderr, "%s\n", ac_last_error());
            return 2;
        }
        printf("%.17g", t);
        for (size_t c = 0; c < n; c++) printf(" %.17g", values[c]);
        if (r > 0) printf(" |");
        for (size_t c = 0; c < 4 * r; c++) printf(" %.17g", rotations[c]);
        printf("\n");
    }
    free(values);
    free(rotations);
    ac_clip_free(clip);
    return 0;
}

/* The whole file at `path` into a malloc'd buffer (NULL if unreadable). */
static uint8_t *read_file(const char *path, size_t *len) {
    FILE *f = fopen(path, "rb");
    if (f == NULL) return NULL;
    uint8_t *data = NULL;
    if (fseek(f, 0, SEEK_END) == 0) {
        long n = ftell(f);
        if (n >= 0 && fseek(f, 0, SEEK_SET) == 0 && (data = malloc((size_t)n + 1)) != NULL) {
            *len = fread(data, 1, (size_t)n, f);
        }
    }
    fclose(f);
    return data;
}

/* The rotation track of one clip at `t` (w x y z). */
static void rotation_at(const ac_clip *clip, double t, double q[4]) {
    OK(ac_clip_evaluate(clip, t, NULL, 0, q, 4));
}

/* A glTF's other animations, by path (`#name`) and from memory with its buffer given. */
static void gltf_animations(const char *testdata) {
    char path[4096];
    ac_clip *turn = fixture(testdata, "two_animations.gltf#turn");
    if (turn == NULL) return;
    size_t n = 9, rotations = 0;
    OK(ac_clip_channel_count(turn, &n));
    OK(ac_clip_rotation_count(turn, &rotations));
    CHECK(n == 0 && rotations == 1, "'turn' is one rotation track: %zu channels, %zu tracks", n, rotations);
    /* A quarter turn about z with zero tangents: halfway, the components' Hermite is half
     * of each, normalized: 45 degrees (float32 data). */
    double q[4];
    rotation_at(turn, 0.25, q);
    const double eighth = 3.14159265358979323846 / 8;
    NEAR(q[0], cos(eighth), 1e-7);
    NEAR(q[3], sin(eighth), 1e-7);
    NEAR(q[1], 0.0, 0.0);

    ac_clip *none = NULL;
    snprintf(path, sizeof path, "%s/two_animations.gltf#walk", testdata);
    REFUSED(ac_clip_load(path, &none), AC_FORMAT, "no animation 'walk' (it has 'move', 'turn')");
    CHECK(none == NULL, "a failed load writes nothing");

    /* From memory: the .gltf and its buffer file, as an engine's own file system has them. */
    size_t json_len = 0, bin_len = 0;
    snprintf(path, sizeof path, "%s/external_buffer.gltf", testdata);
    uint8_t *json = read_file(path, &json_len);
    snprintf(path, sizeof path, "%s/external_buffer.bin", testdata);
    uint8_t *bin = read_file(path, &bin_len);
    CHECK(json != NULL && bin != NULL, "the fixtures under %s", testdata);
    if (json != NULL && bin != NULL) {
        const char *uris[] = {"external_buffer.bin"};
        const uint8_t *buffers[] = {bin};
        size_t lens[] = {bin_len};
        ac_clip *given = NULL;
        OK(ac_clip_from_gltf("external_buffer.gltf", json, json_len, "1", 1, uris, buffers, lens, &given));
        if (given != NULL) {
            double g[4];
            rotation_at(given, 0.25, g);
            CHECK(memcmp(g, q, sizeof q) == 0, "the same animation read from memory gives the same bits");
            ac_clip_free(given);
        }
        ac_clip *first = NULL;
        OK(ac_clip_from_gltf("external_buffer.gltf", json, json_len, NULL, 1, uris, buffers, lens, &first));
        OK(ac_clip_channel_count(first, &n));
        CHECK(n == 3, "NULL picks the first animation ('move': 3 channels), found %zu", n);
        ac_clip_free(first);
        REFUSED(ac_clip_from_gltf("external_buffer.gltf", json, json_len, NULL, 0, NULL, NULL, NULL, &none), AC_FORMAT,
                "'external_buffer.bin', which was not given (given: none)");
        REFUSED(ac_clip_from_gltf("external_buffer.gltf", json, json_len, NULL, 1, NULL, buffers, lens, &none), AC_BAD_ARGUMENT,
                "uris: expected 1 items, found NULL");
        REFUSED(ac_clip_from_gltf("external_buffer.gltf", json, json_len, "Run", 1, uris, buffers, lens, &none), AC_FORMAT,
                "no animation 'Run' (it has 'move', 'turn')");
        CHECK(none == NULL, "a failed read writes nothing");

        /* The names `#name` picks, from the document alone (no buffer given). */
        size_t count = 0, needed = 0;
        OK(ac_gltf_animation_count("external_buffer.gltf", json, json_len, &count));
        CHECK(count == 2, "two animations, found %zu", count);
        char name[8];
        OK(ac_gltf_animation_name("external_buffer.gltf", json, json_len, 1, name, sizeof name, &needed));
        CHECK(strcmp(name, "turn") == 0 && needed == 4, "'%s' (%zu)", name, needed);
        /* Cut to the room given, NUL-terminated; `needed` says how much there was. */
        char small[3] = {'x', 'x', 'x'};
        OK(ac_gltf_animation_name("external_buffer.gltf", json, json_len, 0, small, sizeof small, &needed));
        CHECK(strcmp(small, "mo") == 0 && needed == 4, "'%s' (%zu)", small, needed);
        OK(ac_gltf_animation_name("external_buffer.gltf", json, json_len, 0, NULL, 0, &needed));
        CHECK(needed == 4, "the length alone: %zu", needed);
        needed = 99;
        REFUSED(ac_gltf_animation_name("external_buffer.gltf", json, json_len, 2, name, sizeof name, &needed),
                AC_BAD_ARGUMENT, "index: expected an animation index below 2, found 2");
        CHECK(needed == 99, "a refused call writes nothing");
        REFUSED(ac_gltf_animation_name("external_buffer.gltf", json, json_len, 0, NULL, 4, &needed), AC_BAD_ARGUMENT,
                "buf: expected room for 4 items, found NULL");
        /* A name cut between characters, not inside one: "turn" renamed "t\xc3\xbcr" (four bytes
         * too), then asked into three bytes of room: "t" and the NUL. */
        json[json_len] = 0;
        char *turn_name = strstr((char *)json, "\"turn\"");
        CHECK(turn_name != NULL, "the fixture names 'turn'");
        if (turn_name != NULL) {
            memcpy(turn_name + 1, "t\xc3\xbcr", 4);
            OK(ac_gltf_animation_name("renamed.gltf", json, json_len, 1, small, sizeof small, &needed));
            CHECK(strcmp(small, "t") == 0 && needed == 4, "'%s' (%zu)", small, needed);
        }
        const char anim[] = "animation {\n  range 0 1\n  numchannels 0\n}\n";
        REFUSED(ac_gltf_animation_count("x.anim", (const uint8_t *)anim, sizeof anim - 1, &count), AC_FORMAT,
                "x.anim: not a glTF (.gltf or .glb): only a glTF has named animations");
    }
    free(json);
    free(bin);
    ac_clip_free(turn);
}

int main(int argc, char **argv) {
    if (argc >= 3 && strcmp(argv[1], "dump") == 0) return dump(argv[2], argc - 3, argv + 3);
    if (argc != 2) {
        fprintf(stderr, "usage: test_capi TESTDATA_DIR | test_capi dump FILE TIMES...\n");
        return 2;
    }
    CHECK(ac_version()[0] >= '0' && ac_version()[0] <= '9' && strchr(ac_version(), '.'), "version '%s'", ac_version());
    CHECK(strcmp(ac_last_error(), "") == 0, "no error yet: '%s'", ac_last_error());
    hermite_and_extrapolation();
    weighted_handles();
    refusals();
    clips_and_players(argv[1]);
    compiled_mixing(argv[1]);
    gltf_animations(argv[1]);
    if (failures == 0) printf("test_capi: all checks passed\n");
    return failures ? 1 : 0;
}
