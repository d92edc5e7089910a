/* test_core_events.c — the core's event queue for watchers and the start_at wait: with
 * nobody draining, the queue keeps the newest GN_CORE_EVQ events (the oldest dropped,
 * counted by hand), while every event still becomes a row in the database; an event whose
 * detail is not JSON goes out without a detail but is stored as given; a run submitted to
 * start a second from now waits (its reason says so), then starts by itself and runs to
 * done. */
#include "check.h"
#include "core_int.h"
#include "core_msg.h"
#include "core_util.h"

#include <math.h>
#include <time.h>

static char tmp[] = "/tmp/gn-test-coreev-XXXXXX";

static gn_core *open_core(const char *db)
{
    gn_core_cfg cfg = {.db_path = db, .clock_virtual = 1, .commit_interval = 0.1,
                       .suspend_retry_s = 10, .max_retries = 2};
    gn_err e;
    gn_err_clear(&e);
    gn_core *c = NULL;
    if (gn_core_open(&c, &cfg, &e))
        fprintf(stderr, "core open: %s\n", e.msg);
    return c;
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    size_t len = 0;
    char *plan = slurp_file(GN_SOURCE_DIR "/etc/plans/quick.json", &len);
    CHECK(plan != NULL);
    gn_err e;
    gn_err_clear(&e);
    char db[300];
    snprintf(db, sizeof db, "%s/a.db", tmp);
    gn_core *c = open_core(db);
    CHECK(c != NULL);
    if (!c)
        return check_done("test_core_events");
    long long run = 0;
    CHECK(gn_core_submit(c, plan, len, (double)time(NULL) + 86400, &run, &e) == 0);
    /* What the submission announced: idle → running, waiting. */
    json_t *ev;
    int n = 0, saw_state = 0;
    while (gn_core_next_event(c, &ev)) {
        if (!strcmp(json_string_value(json_object_get(ev, "class")), "STATE")) {
            saw_state++;
            CHECK(!strcmp(json_string_value(json_object_get(ev, "from")), GN_STATE_IDLE));
            CHECK(!strcmp(json_string_value(json_object_get(ev, "to")), GN_STATE_RUNNING));
            CHECK(!strcmp(json_string_value(json_object_get(ev, "reason")), GN_CORE_WHY_WAITING));
        }
        json_decref(ev);
        n++;
    }
    CHECK(saw_state == 1);

    /* GN_CORE_EVQ + 3 events with nobody draining: the first three are dropped. */
    pthread_mutex_lock(&c->mu);
    for (int k = 0; k < GN_CORE_EVQ + 3; k++) {
        char d[32];
        snprintf(d, sizeof d, "{\"n\":%d}", k);
        gn_core_event(c, "note", k == GN_CORE_EVQ + 2 ? "not json" : d);
    }
    pthread_mutex_unlock(&c->mu);
    n = 0;
    int first = -1, ordered = 1, last_has_detail = 1;
    while (gn_core_next_event(c, &ev)) {
        json_t *d = json_object_get(ev, "detail");
        int k = (int)json_integer_value(json_object_get(d, "n"));
        if (n == 0)
            first = k;
        else if (d && k != first + n)
            ordered = 0;
        last_has_detail = d != NULL;
        CHECK(!strcmp(json_string_value(json_object_get(ev, "kind")), "note"));
        CHECK(json_integer_value(json_object_get(ev, "run")) == run);
        json_decref(ev);
        n++;
    }
    CHECK_MSG(n == GN_CORE_EVQ, "%d events queued", n);
    CHECK_MSG(first == 3, "oldest kept: %d", first);
    CHECK(ordered == 1);
    CHECK(last_has_detail == 0); /* "not json" is not sent as a detail */
    gn_core_status st;
    gn_core_status_get(c, &st);
    CHECK_MSG(strcmp(st.last_event, "note not json") == 0, "%s", st.last_event);
    CHECK(gn_core_abort(c, &e) == 0);
    CHECK(wait_state(c, GN_STATE_ABORTED, 10) == 0);
    gn_core_close(c);
    /* Every one of them is in the database, the bad detail as given. */
    CHECK(db_scalar(db, "SELECT count(*) FROM event WHERE kind='note'") == GN_CORE_EVQ + 3);
    CHECK(db_scalar(db, "SELECT count(*) FROM event WHERE kind='note' AND detail='not json'") == 1);
    CHECK(db_scalar(db, "SELECT min(json_extract(detail,'$.n')) FROM event WHERE kind='note' AND "
                        "detail != 'not json'") == 0);

    /* start_at a second or two ahead: waiting, then it starts by itself and finishes. */
    snprintf(db, sizeof db, "%s/b.db", tmp);
    c = open_core(db);
    CHECK(c != NULL);
    if (c) {
        double at = (double)time(NULL) + 2;
        CHECK(gn_core_submit(c, plan, len, at, &run, &e) == 0);
        gn_core_status_get(c, &st);
        CHECK(strcmp(st.reason, GN_CORE_WHY_WAITING) == 0 && st.start_at == at);
        CHECK(st.step == 0);
        CHECK(wait_state(c, GN_STATE_DONE, 60) == 0);
        CHECK((double)time(NULL) >= at);
        gn_core_status_get(c, &st);
        CHECK(isnan(st.start_at) && st.steps > 0 && st.step == st.steps && st.progress == 1);
        gn_core_close(c);
    }
    CHECK(db_scalar(db, "SELECT count(*) FROM run_state WHERE state='done'") == 1);

    free(plan);
    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_core_events");
}
