/* Slurm scripts of a study (granseg/slurm.h): `granseg batch --slurm` and `granseg paper
   --slurm` write the same two scripts, differing only in their names and command lines. */
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "granseg/atomic_file.h"
#include "granseg/fs_util.h"
#include "granseg/path.h"
#include "granseg/slurm.h"

/* A word for sh: bare when it is made of letters, digits, '_' and '-' only (the command and
   option names), else in single quotes. */
static void put_word(FILE *out, const char *w)
{
    if (w[0] && strspn(w, "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-") ==
                    strlen(w)) {
        fputs(w, out);
        return;
    }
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
static gs_status script_commit(gs_atomic_file *f, const char *path)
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

static gs_status write_script(const gs_slurm_job *job, const char *path, int after)
{
    gs_atomic_file *f;
    gs_status s = gs_atomic_open(path, &f);
    if (s)
        return s;
    FILE *out = gs_atomic_stream(f);
    fprintf(out, "#!/bin/sh\n");
    if (after) {
        fprintf(out, "#SBATCH --job-name=granseg-%s\n", job->after_name);
        fprintf(out, "#SBATCH --output=%s/slurm-%s-%%j.out\n", job->dir, job->after_name);
    } else {
        fprintf(out, "#SBATCH --job-name=granseg-%s\n", job->command);
        fprintf(out, "#SBATCH --array=0-%zu\n", job->n_tasks - 1);
        fprintf(out, "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n");
        fprintf(out, "#SBATCH --output=%s/slurm-%%A_%%a.out\n", job->dir);
    }
    fprintf(out, "# written by granseg %s --slurm; submit with sbatch (or use --submit)\n",
            job->command);
    fprintf(out, "set -e\n");
    for (size_t i = 0; i < job->argc; i++) {
        if (i)
            fputc(' ', out);
        put_word(out, job->argv[i]);
    }
    if (after)
        fprintf(out, " %s --quiet\n", job->after_option);
    else
        fputs(" --sim \"$SLURM_ARRAY_TASK_ID\" --quiet\n", out);
    return script_commit(f, path);
}

/* Runs `cmd` and reads the job id that `sbatch --parsable` prints. */
static gs_status submit(const char *cmd, char *id, size_t size)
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

/* "sbatch --parsable OPTIONS SCRIPT" for sh, the script's path quoted as the scripts quote
   their words. */
static gs_status sbatch_line(char *cmd, size_t size, const char *options, const char *script)
{
    char *text = NULL;
    size_t len = 0;
    FILE *out = open_memstream(&text, &len);
    if (!out)
        return gs_error(GS_ERR_NOMEM, "slurm: cannot allocate a command line");
    fprintf(out, "sbatch --parsable %s", options);
    put_word(out, script);
    int bad = fclose(out) != 0;
    gs_status s = bad ? gs_error(GS_ERR_NOMEM, "slurm: cannot allocate a command line")
                      : gs_path_format(cmd, size, "%s", text);
    free(text);
    return s;
}

/* The array, then the job that runs after all of it, whatever its tasks' exit codes (afterany:
   the aggregate or drawing reports what is missing); their ids go to DIR/slurm_jobs.txt. */
static gs_status submit_pair(const char *dir, const char *array, const char *after,
                             const char *after_name, char *array_id, char *after_id, size_t size)
{
    char cmd[3 * PATH_MAX];
    gs_status s = sbatch_line(cmd, sizeof cmd, "", array);
    if (!s)
        s = submit(cmd, array_id, size);
    if (!s) {
        char dependency[192];
        snprintf(dependency, sizeof dependency, "--dependency=afterany:%s ", array_id);
        s = sbatch_line(cmd, sizeof cmd, dependency, after);
    }
    if (!s)
        s = submit(cmd, after_id, size);
    if (s)
        return s;
    char ids[PATH_MAX];
    if ((s = gs_path_join(ids, sizeof ids, dir, "slurm_jobs.txt")))
        return s;
    gs_atomic_file *f;
    s = gs_atomic_open(ids, &f);
    if (s)
        return s;
    if (fprintf(gs_atomic_stream(f), "array %s\n%s %s\n", array_id, after_name, after_id) < 0) {
        s = gs_error(GS_ERR_IO, "slurm: %s: %s", ids, strerror(errno));
        gs_atomic_abort(f);
        return s;
    }
    return gs_atomic_commit(f);
}

gs_status gs_slurm_write(const gs_slurm_job *job)
{
    if (job->n_tasks == 0)
        return gs_error(GS_ERR_INVALID, "slurm: no simulations");
    char array[PATH_MAX], after[PATH_MAX];
    gs_status s = gs_path_join(array, sizeof array, job->dir, job->array_script);
    if (!s)
        s = gs_path_join(after, sizeof after, job->dir, job->after_script);
    if (!s)
        s = gs_fs_mkdir_p(job->dir);
    if (!s)
        s = write_script(job, array, 0);
    if (!s)
        s = write_script(job, after, 1);
    if (s || !job->submit)
        return s;
    char array_id[128], after_id[128];
    s = submit_pair(job->dir, array, after, job->after_name, array_id, after_id, sizeof array_id);
    if (s)
        return s;
    if (!job->quiet)
        fprintf(stderr, "granseg %s: submitted job array %s (%zu tasks) and %s job %s\n",
                job->command, array_id, job->n_tasks, job->after_name, after_id);
    return GS_OK;
}
