/* How a directory was made (granseg/report.h): DIR/provenance.ini, written by the command that
   made it and read by its report. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include "granseg/atomic_file.h"
#include "granseg/build_info.h"
#include "granseg/fs_util.h"
#include "granseg/path.h"
#include "granseg/report.h"

static double seconds(struct timeval tv)
{
    return (double)tv.tv_sec + 1e-6 * (double)tv.tv_usec;
}

/* The command line with the program named "granseg" (the path it was started by says where the
   binary is, not what the user ran) and arguments quoted where a shell would need it. */
static void command_line(char *out, size_t size)
{
    snprintf(out, size, "granseg");
    FILE *f = fopen("/proc/self/cmdline", "rb");
    if (!f)
        return;
    char buf[8192];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    size_t used = strlen(out);
    for (size_t at = strlen(buf) + 1; at < n; at += strlen(buf + at) + 1) {
        const char *arg = buf + at;
        int plain = *arg != 0 && strspn(arg, "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                             "0123456789-_./=,:+@%") == strlen(arg);
        int w = snprintf(out + used, size - used, plain ? " %s" : " '%s'", arg);
        if (w < 0 || (size_t)w >= size - used)
            break;
        used += (size_t)w;
    }
}

static void cpu_model(char *out, size_t size)
{
    snprintf(out, size, "unknown CPU");
    FILE *f = fopen("/proc/cpuinfo", "r");
    char line[512];
    while (f && fgets(line, sizeof line, f)) {
        if (strncmp(line, "model name", 10) == 0) {
            const char *v = strchr(line, ':');
            if (v) {
                v += strspn(v + 1, " \t") + 1;
                snprintf(out, size, "%.*s", (int)strcspn(v, "\n"), v);
            }
            break;
        }
    }
    if (f)
        fclose(f);
    size_t used = strlen(out);
    snprintf(out + used, size - used, ", %ld cores", sysconf(_SC_NPROCESSORS_ONLN));
}

void gs_provenance_measure(const char *kind, double wall_s, gs_provenance *p)
{
    memset(p, 0, sizeof *p);
    snprintf(p->kind, sizeof p->kind, "%s", kind);
    command_line(p->command, sizeof p->command);
    snprintf(p->commit, sizeof p->commit, "%s", gs_build_commit());
    time_t now = time(NULL);
    struct tm tm;
    gmtime_r(&now, &tm);
    strftime(p->date, sizeof p->date, "%Y-%m-%dT%H:%M:%SZ", &tm);
    cpu_model(p->cpu, sizeof p->cpu);
    struct rusage self, children;
    getrusage(RUSAGE_SELF, &self);
    getrusage(RUSAGE_CHILDREN, &children);
    p->cpu_s = seconds(self.ru_utime) + seconds(self.ru_stime) + seconds(children.ru_utime) +
               seconds(children.ru_stime);
    p->wall_s = wall_s;
    p->estimate_s = -1;
}

gs_status gs_provenance_write(const char *dir, const gs_provenance *p)
{
    char path[4096];
    gs_status s = gs_path_join(path, sizeof path, dir, "provenance.ini");
    gs_atomic_file *f = NULL;
    if (!s)
        s = gs_atomic_open(path, &f);
    if (s)
        return s;
    FILE *out = gs_atomic_stream(f);
    fprintf(out,
            "; how this directory was made; granseg report reads it into index.html\n"
            "[provenance]\nkind = %s\ncommand = %s\ncommit = %s\ndate = %s\ncpu = %s\n"
            "cpu_s = %.3f\nwall_s = %.3f\n",
            p->kind, p->command, p->commit, p->date, p->cpu, p->cpu_s, p->wall_s);
    if (p->estimate_s >= 0)
        fprintf(out, "estimate_s = %.3f\n", p->estimate_s);
    return gs_atomic_commit(f);
}

gs_status gs_provenance_read(const char *dir, gs_provenance *p)
{
    memset(p, 0, sizeof *p);
    p->estimate_s = -1;
    p->cpu_s = p->wall_s = NAN;
    char path[4096];
    gs_status s = gs_path_join(path, sizeof path, dir, "provenance.ini");
    FILE *in = NULL;
    if (!s)
        s = gs_fs_open_input(path, "provenance", 1 << 16, &in, NULL);
    if (s)
        return s;
    char line[4400];
    int lineno = 0;
    while (!s && fgets(line, sizeof line, in)) {
        lineno++;
        line[strcspn(line, "\n")] = 0;
        if (line[0] == ';' || line[0] == 0 || strcmp(line, "[provenance]") == 0)
            continue;
        char *eq = strstr(line, " = ");
        if (!eq) {
            s = gs_error(GS_ERR_PARSE, "%s:%d: not a 'key = value' line", path, lineno);
            break;
        }
        *eq = 0;
        const char *key = line, *value = eq + 3;
        if (strcmp(key, "kind") == 0)
            snprintf(p->kind, sizeof p->kind, "%s", value);
        else if (strcmp(key, "command") == 0)
            snprintf(p->command, sizeof p->command, "%s", value);
        else if (strcmp(key, "commit") == 0)
            snprintf(p->commit, sizeof p->commit, "%s", value);
        else if (strcmp(key, "date") == 0)
            snprintf(p->date, sizeof p->date, "%s", value);
        else if (strcmp(key, "cpu") == 0)
            snprintf(p->cpu, sizeof p->cpu, "%s", value);
        else if (strcmp(key, "cpu_s") == 0)
            p->cpu_s = strtod(value, NULL);
        else if (strcmp(key, "wall_s") == 0)
            p->wall_s = strtod(value, NULL);
        else if (strcmp(key, "estimate_s") == 0)
            p->estimate_s = strtod(value, NULL);
        else
            s = gs_error(GS_ERR_PARSE, "%s:%d: unknown key '%s'", path, lineno, key);
    }
    fclose(in);
    return s;
}
