/* Slurm: the batch as a job array (task k runs distinct simulation k in the run store with
   `granseg batch --sim k`, which resumes what a preempted task left with checkpoints) plus a
   collect job that waits for the whole array (afterany: members that failed are reported, not
   waited on) and draws the members from the store and aggregates them. */
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "granseg/atomic_file.h"
#include "granseg/batch.h"
#include "granseg/fs_util.h"
#include "scene/slurm_script.h"

/* A word for sh, in single quotes. */
void gs_slurm_put_quoted(FILE *out, const char *w)
{
    fputc('\'', out);
    for (const char *c = w; *c; c++) {
        if (*c == '\'')
            fputs("'\\''", out);
        else
            fputc(*c, out);
    }
    fputc('\'', out);
}

/* Closes a script written through `f`: whole and executable, or not there at all. */
gs_status gs_slurm_script_commit(gs_atomic_file *f, const char *path)
{
    if (ferror(gs_atomic_stream(f))) {
        gs_atomic_abort(f);
        return gs_error(GS_ERR_IO, "slurm: cannot write %s", path);
    }
    gs_status s = gs_atomic_commit(f);
    if (!s)
        chmod(path, 0755);
    return s;
}

/* The batch command line that the scripts run, with absolute paths (jobs start elsewhere). */
static void put_batch_command(FILE *out, const gs_batch_options *opt, const char *preset_abs,
                              const char *out_abs, const char *store_abs)
{
    gs_slurm_put_quoted(out, opt->exe);
    fputs(" batch ", out);
    gs_slurm_put_quoted(out, preset_abs);
    for (size_t i = 0; i < opt->n_sets; i++) {
        fputs(" --set ", out);
        gs_slurm_put_quoted(out, opt->sets[i]);
    }
    fputs(" --store ", out);
    gs_slurm_put_quoted(out, store_abs);
    fputs(" --out ", out);
    gs_slurm_put_quoted(out, out_abs);
    fputs(" --quiet", out);
}

static gs_status write_script(const char *path, const gs_batch_options *opt, const char *preset,
                              const char *out_dir, const char *store, size_t n, int collect)
{
    gs_atomic_file *f;
    gs_status s = gs_atomic_open(path, &f);
    if (s)
        return s;
    FILE *out = gs_atomic_stream(f);
    fprintf(out, "#!/bin/sh\n");
    if (collect) {
        fprintf(out, "#SBATCH --job-name=granseg-collect\n");
        fprintf(out, "#SBATCH --output=%s/slurm-collect-%%j.out\n", out_dir);
    } else {
        fprintf(out, "#SBATCH --job-name=granseg-batch\n");
        fprintf(out, "#SBATCH --array=0-%zu\n", n - 1);
        fprintf(out, "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n");
        fprintf(out, "#SBATCH --output=%s/slurm-%%A_%%a.out\n", out_dir);
    }
    fprintf(out, "# written by granseg batch --slurm; submit with sbatch (or use --submit)\n");
    fprintf(out, "set -e\n");
    put_batch_command(out, opt, preset, out_dir, store);
    fputs(collect ? " --collect\n" : " --sim \"$SLURM_ARRAY_TASK_ID\"\n", out);
    return gs_slurm_script_commit(f, path);
}

/* Runs `cmd` and reads the job id that `sbatch --parsable` prints. */
gs_status gs_slurm_submit(const char *cmd, char *id, size_t size)
{
    FILE *p = popen(cmd, "r");
    if (!p)
        return gs_error(GS_ERR_UNAVAILABLE, "slurm: cannot run '%s': %s", cmd, strerror(errno));
    char line[256] = {0};
    if (!fgets(line, sizeof line, p))
        line[0] = 0;
    int rc = pclose(p);
    line[strcspn(line, ";\r\n")] = 0; /* "jobid;cluster" on federated setups */
    if (rc != 0 || !line[0])
        return gs_error(GS_ERR_UNAVAILABLE, "slurm: '%s' failed (exit %d); is Slurm reachable?",
                        cmd, rc);
    snprintf(id, size, "%s", line);
    return GS_OK;
}

/* The array, then the job that runs after all of it, whatever its tasks' exit codes (afterany:
   the aggregate or drawing reports what is missing); their ids go to DIR/slurm_jobs.txt. */
gs_status gs_slurm_submit_pair(const char *dir, const char *array, const char *after,
                               const char *after_name, char *array_id, char *after_id, size_t size)
{
    char cmd[3 * PATH_MAX];
    snprintf(cmd, sizeof cmd, "sbatch --parsable '%s'", array);
    gs_status s = gs_slurm_submit(cmd, array_id, size);
    if (!s) {
        snprintf(cmd, sizeof cmd, "sbatch --parsable --dependency=afterany:%s '%s'", array_id,
                 after);
        s = gs_slurm_submit(cmd, after_id, size);
    }
    if (s)
        return s;
    char ids[PATH_MAX + 32];
    snprintf(ids, sizeof ids, "%s/slurm_jobs.txt", dir);
    FILE *f = fopen(ids, "w");
    if (!f)
        return gs_error(GS_ERR_IO, "slurm: %s: %s", ids, strerror(errno));
    fprintf(f, "array %s\n%s %s\n", array_id, after_name, after_id);
    if (fclose(f) != 0)
        return gs_error(GS_ERR_IO, "slurm: %s: %s", ids, strerror(errno));
    return GS_OK;
}

gs_status gs_batch_write_slurm(const gs_batch_options *opt, size_t n, int do_submit)
{
    if (n == 0)
        return gs_error(GS_ERR_INVALID, "slurm: no simulations");
    gs_status s = gs_fs_mkdir_p(opt->out_dir);
    if (!s)
        s = gs_fs_mkdir_p(opt->store);
    if (s)
        return s;
    char preset[PATH_MAX], out_dir[PATH_MAX], store[PATH_MAX];
    if (!realpath(opt->store, store))
        return gs_error(GS_ERR_IO, "slurm: %s: %s", opt->store, strerror(errno));
    if (!realpath(opt->preset, preset))
        return gs_error(GS_ERR_IO, "slurm: %s: %s", opt->preset, strerror(errno));
    if (!realpath(opt->out_dir, out_dir))
        return gs_error(GS_ERR_IO, "slurm: %s: %s", opt->out_dir, strerror(errno));
    char array[PATH_MAX + 32], collect[PATH_MAX + 32];
    snprintf(array, sizeof array, "%s/batch.sbatch", out_dir);
    snprintf(collect, sizeof collect, "%s/aggregate.sbatch", out_dir);
    s = write_script(array, opt, preset, out_dir, store, n, 0);
    if (!s)
        s = write_script(collect, opt, preset, out_dir, store, n, 1);
    if (s || !do_submit)
        return s;
    char array_id[128], collect_id[128];
    s = gs_slurm_submit_pair(out_dir, array, collect, "collect", array_id, collect_id,
                             sizeof array_id);
    if (s)
        return s;
    if (!opt->quiet)
        fprintf(stderr, "granseg batch: submitted job array %s (%zu tasks) and collect job %s\n",
                array_id, n, collect_id);
    return GS_OK;
}
