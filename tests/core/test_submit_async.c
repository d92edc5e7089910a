/* test_submit_async.c — the control loop never blocks on a compile: the real core behind
 * the real control server, a client submitting the two-day plan (seconds of compiling
 * before this issue, a fraction of one after), and a second client whose STATUS is
 * answered while the first one's SUBMIT is still owed, whose own SUBMIT is refused at
 * once ("being compiled"), and which sees the run once the first client has its
 * SUBMITTED. A client that disconnects while its plan compiles leaves the run created
 * and the daemon serving. */
#include "check.h"
#include "core_util.h"
#include "proto.h"

#include <poll.h>
#include <pthread.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

static char tmp[] = "/tmp/gn-test-subasync-XXXXXX";

typedef struct loop {
    gn_server *srv;
    volatile int stop;
} loop;

static void *serve(void *arg)
{
    loop *l = arg;
    gn_err e = {0};
    while (!__atomic_load_n(&l->stop, __ATOMIC_ACQUIRE))
        if (gn_server_poll(l->srv, 20, &e))
            break;
    return NULL;
}

/* A raw connection: the banner read, then lines written without waiting. */
static int raw_connect(const char *path)
{
    int fd = socket(AF_UNIX, SOCK_STREAM, 0);
    struct sockaddr_un sa = {.sun_family = AF_UNIX};
    memcpy(sa.sun_path, path, strlen(path) + 1);
    if (connect(fd, (struct sockaddr *)&sa, sizeof sa) != 0)
        return -1;
    return fd;
}

/* Read from fd until a line containing `want` arrives (or timeout_s); 1 when seen. */
static int read_until(int fd, const char *want, double timeout_s, char *buf, size_t n)
{
    size_t got = 0;
    buf[0] = 0;
    for (double t = 0; t < timeout_s; t += 0.01) {
        struct pollfd p = {.fd = fd, .events = POLLIN};
        if (poll(&p, 1, 10) == 1) {
            ssize_t r = read(fd, buf + got, n - 1 - got);
            if (r <= 0)
                return 0;
            got += (size_t)r;
            buf[got] = 0;
            if (strstr(buf, want))
                return 1;
        }
    }
    return 0;
}

static char *submit_line(const char *plan_path, int id)
{
    size_t len;
    char *plan = slurp_file(plan_path, &len);
    json_error_t je;
    json_t *pj = json_loads(plan, 0, &je);
    free(plan);
    json_t *req = json_pack("{s:s,s:i,s:o}", "class", "SUBMIT", "id", id, "plan", pj);
    char *line = json_dumps(req, JSON_COMPACT);
    json_decref(req);
    size_t n = strlen(line);
    line = realloc(line, n + 2);
    line[n] = '\n';
    line[n + 1] = 0;
    return line;
}

int main(void)
{
    if (!mkdtemp(tmp))
        return 1;
    char db[300], sock[300], buf[65536];
    snprintf(db, sizeof db, "%s/s.db", tmp);
    snprintf(sock, sizeof sock, "%s/g.sock", tmp);
    gn_err e;
    gn_err_clear(&e);
    gn_core_cfg cfg = {.db_path = db, .clock_virtual = 1, .clock_speed = 1,
                       .commit_interval = 0.1, .suspend_retry_s = 20, .max_retries = 3};
    gn_core *c;
    CHECK_MSG(gn_core_open(&c, &cfg, &e) == 0, "%s", e.msg);
    gn_server *srv;
    gn_server_cfg sc = {.socket_path = sock};
    CHECK_MSG(gn_server_open(&srv, c, &sc, &e) == 0, "%s", e.msg);
    loop l = {srv, 0};
    pthread_t th;
    pthread_create(&th, NULL, serve, &l);

    /* Client A submits the two-day plan and does not wait. */
    int a = raw_connect(sock);
    CHECK(a >= 0);
    CHECK(read_until(a, "\"VERSION\"", 5, buf, sizeof buf));
    char *line = submit_line(GN_SOURCE_DIR "/etc/plans/two-day-transmitting.json", 7);
    CHECK(write(a, line, strlen(line)) == (ssize_t)strlen(line));
    free(line);

    /* Client B: answered while A's reply is owed. */
    gn_client *b;
    CHECK_MSG(gn_client_connect(&b, sock, 5, &e) == 0, "%s", e.msg);
    json_t *reply = NULL;
    CHECK(gn_client_request(b, json_pack("{s:s}", "class", "STATUS"), &reply, 5, &e) == 0);
    CHECK(!strcmp(json_string_value(json_object_get(reply, "class")), "STATUS"));
    json_decref(reply);
    struct pollfd pa = {.fd = a, .events = POLLIN};
    CHECK_MSG(poll(&pa, 1, 0) == 0, "A's SUBMIT was answered before B's STATUS: the loop "
                                    "compiled the plan itself");
    /* B's own SUBMIT is refused at once, before any compiling. */
    json_t *qp = json_pack("{s:{s:s},s:{s:[[f,f]]}}", "sample", "name", "b", "incident", "list",
                           10.0, 0.0);
    reply = NULL;
    int qrc = gn_client_request(b, json_pack("{s:s,s:o}", "class", "SUBMIT", "plan", qp), &reply,
                                5, &e);
    /* The client library turns an ERROR reply into GN_ESTATE with the daemon's message. */
    CHECK_MSG(qrc == GN_ESTATE && !reply && strstr(e.msg, "being compiled"),
              "second submit: %d %s", qrc, e.msg);
    json_decref(reply);
    gn_err_clear(&e);

    /* A gets its run. */
    CHECK_MSG(read_until(a, "SUBMITTED", 120, buf, sizeof buf), "A got: %s", buf);
    CHECK(strstr(buf, "\"id\":7") && strstr(buf, "\"run\":1"));
    CHECK(gn_client_request(b, json_pack("{s:s}", "class", "STATUS"), &reply, 5, &e) == 0);
    CHECK(json_integer_value(json_object_get(reply, "run")) == 1);
    json_decref(reply);
    CHECK(gn_client_request(b, json_pack("{s:s}", "class", "ABORT"), &reply, 5, &e) == 0);
    json_decref(reply);
    CHECK(wait_state(c, GN_STATE_ABORTED, 30) == 0);

    /* A submits again and leaves before the answer: the run is created all the same. */
    line = submit_line(GN_SOURCE_DIR "/etc/plans/quick.json", 8);
    CHECK(write(a, line, strlen(line)) == (ssize_t)strlen(line));
    free(line);
    close(a);
    int seen = 0;
    for (int k = 0; k < 2000 && !seen; k++) {
        gn_core_status st;
        gn_core_status_get(c, &st);
        seen = st.run == 2;
        nap(0.01);
    }
    CHECK(seen);
    CHECK(gn_client_request(b, json_pack("{s:s}", "class", "STATUS"), &reply, 5, &e) == 0);
    CHECK(json_integer_value(json_object_get(reply, "run")) == 2);
    json_decref(reply);
    gn_client_close(b);

    __atomic_store_n(&l.stop, 1, __ATOMIC_RELEASE);
    pthread_join(th, NULL);
    gn_server_close(srv);
    gn_core_close(c);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
    CHECK(system(cmd) == 0);
    return check_done("test_submit_async");
}
