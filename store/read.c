/* read.c — readers for exports and post stages: the streams of a run and the samples of
 * a stream, in stored order, through callbacks (no result set is held in memory). */
#include "store_int.h"

#include <math.h>
#include <sqlite3.h>

static const char *col_text(sqlite3_stmt *st, int k)
{
    return (const char *)sqlite3_column_text(st, k);
}

static double col_opt(sqlite3_stmt *st, int k)
{
    return sqlite3_column_type(st, k) == SQLITE_NULL ? NAN : sqlite3_column_double(st, k);
}

int gn_store_streams(gn_store *s, int64_t run, int (*fn)(void *ctx, const gn_stream_info *si),
                     void *ctx, gn_err *e)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db,
                           "SELECT id,run_id,kind,theta_i,phi_i,hemisphere,quantity,unit,"
                           "channels,upphi,normalised,source,header,"
                           "(SELECT COALESCE(max(n),0) FROM stream_count c "
                           "WHERE c.stream_id=stream.id) "
                           "FROM stream WHERE run_id=? ORDER BY id",
                           -1, &st, NULL) != SQLITE_OK)
        return gn_store_fail(s, "list streams", e);
    sqlite3_bind_int64(st, 1, run);
    int rc = 0, step;
    while ((step = sqlite3_step(st)) == SQLITE_ROW) {
        gn_stream_info si;
        si.id = sqlite3_column_int64(st, 0);
        si.run = sqlite3_column_int64(st, 1);
        si.kind = col_text(st, 2);
        si.theta_i = sqlite3_column_double(st, 3);
        si.phi_i = sqlite3_column_double(st, 4);
        const char *h = col_text(st, 5);
        si.hemisphere = h ? h[0] : 0;
        si.quantity = col_text(st, 6);
        si.unit = col_text(st, 7);
        si.channels = sqlite3_column_int(st, 8);
        si.upphi = sqlite3_column_double(st, 9);
        si.normalised = sqlite3_column_int(st, 10);
        si.source = col_text(st, 11);
        si.header_json = col_text(st, 12);
        si.samples = sqlite3_column_int64(st, 13);
        if ((rc = fn(ctx, &si)))
            break;
    }
    if (!rc && step != SQLITE_DONE)
        rc = gn_store_fail(s, "list streams", e);
    sqlite3_finalize(st);
    return rc;
}

int gn_store_samples(gn_store *s, int64_t stream, int (*fn)(void *ctx, const gn_sample *smp),
                     void *ctx, gn_err *e)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->db,
                           "SELECT stream_id,t,theta,phi,v0,v1,v2,ax1,ax2,ax3,ax4,gain,integ,"
                           "monitor,flags,sigma FROM sample WHERE stream_id=? ORDER BY id",
                           -1, &st, NULL) != SQLITE_OK)
        return gn_store_fail(s, "read samples", e);
    sqlite3_bind_int64(st, 1, stream);
    int rc = 0, step;
    while ((step = sqlite3_step(st)) == SQLITE_ROW) {
        gn_sample x;
        x.stream = sqlite3_column_int64(st, 0);
        x.t = col_opt(st, 1);
        x.theta = sqlite3_column_double(st, 2);
        x.phi = sqlite3_column_double(st, 3);
        for (int k = 0; k < 3; k++)
            x.v[k] = col_opt(st, 4 + k);
        for (int k = 0; k < 4; k++)
            x.ax[k] = col_opt(st, 7 + k);
        x.gain = sqlite3_column_type(st, 11) == SQLITE_NULL ? -1 : sqlite3_column_int(st, 11);
        x.integ = col_opt(st, 12);
        x.monitor = col_opt(st, 13);
        x.flags = (uint32_t)sqlite3_column_int64(st, 14);
        x.sigma = col_opt(st, 15);
        if ((rc = fn(ctx, &x)))
            break;
    }
    if (!rc && step != SQLITE_DONE)
        rc = gn_store_fail(s, "read samples", e);
    sqlite3_finalize(st);
    return rc;
}
