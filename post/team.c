/* team.c — gn_post_team: one function run by a team of threads sharing its argument (the
 * slice caches' node tables, the albedo jobs), the calling thread one of them. */
#include "internal.h"

#include <pthread.h>

void gn_post_team(int nthreads, void *(*fn)(void *), void *arg)
{
    if (nthreads < 1)
        nthreads = 1;
    if (nthreads > GN_POST_TEAM_MAX)
        nthreads = GN_POST_TEAM_MAX;
    pthread_t th[GN_POST_TEAM_MAX];
    int started = 0;
    for (int k = 1; k < nthreads; k++)
        if (pthread_create(&th[started], NULL, fn, arg) == 0)
            started++;
    fn(arg); /* this thread works too; with no other thread it does all */
    for (int k = 0; k < started; k++)
        pthread_join(th[k], NULL);
}
