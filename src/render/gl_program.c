#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render/gl_private.h"

const char *gs_gl_shader_text(const char *name)
{
    for (size_t i = 0; gs_shader_sources[i].name; i++)
        if (strcmp(gs_shader_sources[i].name, name) == 0)
            return gs_shader_sources[i].text;
    return NULL;
}

/* Mesa logs "0:LINE(COL): error: ...", NVIDIA "0(LINE) : error ..."; either way the first
 * number after "0:" or "0(" is the line. */
static int log_line(const char *log)
{
    int line = 0;
    if (sscanf(log, "0:%d", &line) == 1 || sscanf(log, "0(%d", &line) == 1)
        return line;
    return 0;
}

/* The status and log getters and the deleter, of one signature for shaders and programs. */
typedef void(APIENTRYP gl_get_iv)(GLuint obj, GLenum pname, GLint *params);
typedef void(APIENTRYP gl_get_log)(GLuint obj, GLsizei size, GLsizei *length, GLchar *log);
typedef void(APIENTRYP gl_delete)(GLuint obj);

/* A shader's or a program's status, read with the functions of its kind. On failure the object
 * is deleted and `log` holds the first line of its info log. */
static int gl_object_ok(GLuint obj, GLenum status, gl_get_iv get_iv, gl_get_log get_log,
                        gl_delete del, char *log, GLsizei size)
{
    GLint ok = 0;
    get_iv(obj, status, &ok);
    if (ok)
        return 1;
    log[0] = '\0';
    get_log(obj, size, NULL, log);
    del(obj);
    log[strcspn(log, "\n")] = '\0';
    return 0;
}

gs_status gs_gl_shader_compile(GLenum type, const char *name, const char *text, GLuint *out)
{
    GLuint sh = glCreateShader(type);
    glShaderSource(sh, 1, &text, NULL);
    glCompileShader(sh);
    char log[1024];
    if (!gl_object_ok(sh, GL_COMPILE_STATUS, glGetShaderiv, glGetShaderInfoLog, glDeleteShader, log,
                      sizeof log))
        return gs_error(GS_ERR_UNAVAILABLE, "shaders/%s:%d: %s", name, log_line(log), log);
    *out = sh;
    return GS_OK;
}

gs_status gs_gl_program(const char *vert_name, const char *frag_name, GLuint *out)
{
    GLuint vs, fs;
    const char *vt = gs_gl_shader_text(vert_name), *ft = gs_gl_shader_text(frag_name);
    if (!vt || !ft)
        return gs_error(GS_ERR_UNAVAILABLE, "shader %s is not embedded in this build",
                        vt ? frag_name : vert_name);
    gs_status s = gs_gl_shader_compile(GL_VERTEX_SHADER, vert_name, vt, &vs);
    if (s)
        return s;
    s = gs_gl_shader_compile(GL_FRAGMENT_SHADER, frag_name, ft, &fs);
    if (s) {
        glDeleteShader(vs);
        return s;
    }
    GLuint prog = glCreateProgram();
    glAttachShader(prog, vs);
    glAttachShader(prog, fs);
    glLinkProgram(prog);
    glDeleteShader(vs);
    glDeleteShader(fs);
    char log[1024];
    if (!gl_object_ok(prog, GL_LINK_STATUS, glGetProgramiv, glGetProgramInfoLog, glDeleteProgram,
                      log, sizeof log))
        return gs_error(GS_ERR_UNAVAILABLE, "linking shaders/%s + shaders/%s: %s", vert_name,
                        frag_name, log);
    *out = prog;
    return GS_OK;
}
