// The llvmpipe reference of issue 7: Mesa's software OpenGL (through OSMesa) on the scenes of
// `scenes/bench/`: the same sphere (illum-mesh's `sphere(segments)`), camera, light and
// material, back faces culled, Blinn specular per fragment (Phong) or per vertex (Gouraud).
// Not part of the build. On Debian:
//
//   apt-get install libosmesa6-dev
//   gcc -O2 -o /tmp/llvmpipe-bench xtask/llvmpipe/bench.c -lOSMesa -lm
//   /tmp/llvmpipe-bench 1000 phong 1920 1080          # the 1M sphere, RGBA8 framebuffer
//   /tmp/llvmpipe-bench 1000 gouraud 1920 1080 float  # into an RGBA32F framebuffer, as illum
//   /tmp/llvmpipe-bench 32 phong 1920 1080            # the low-poly sphere
//
// A frame is glClear, one glDrawElements and glFinish; the line printed gives the median and
// the minimum of 20 frames after one warm-up frame, and the covered pixels (illum's
// `sphere-1m-phong` covers 864,412). llvmpipe uses every core (LP_NUM_THREADS sets it).
#define GL_GLEXT_PROTOTYPES
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now_ms(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec * 1e3 + t.tv_nsec / 1e6; }
static int cmp(const void *a, const void *b) { double x = *(double*)a, y = *(double*)b; return x < y ? -1 : x > y; }

static const char *vs_phong =
  "#version 130\nin vec3 pos; in vec3 nrm; uniform mat4 mvp; out vec3 P; out vec3 N;\n"
  "void main(){ P = pos; N = nrm; gl_Position = mvp * vec4(pos,1.0); }\n";
static const char *fs_phong =
  "#version 130\nin vec3 P; in vec3 N; out vec4 color;\n"
  "uniform vec3 eye; uniform vec3 lpos;\n"
  "vec3 shade(vec3 p, vec3 n){ vec3 ka=vec3(0.6), kd=vec3(0.7,0.5,0.3), ks=vec3(0.5);\n"
  " vec3 c = ka*vec3(0.2); vec3 l = normalize(lpos-p); vec3 v = normalize(eye-p); float ndl = dot(n,l);\n"
  " if (ndl > 0.0) { vec3 h = normalize(l+v); c += kd*ndl + ks*pow(max(dot(n,h),0.0),40.0); } return c; }\n"
  "void main(){ color = vec4(shade(P, normalize(N)),1.0); }\n";
static const char *vs_gouraud =
  "#version 130\nin vec3 pos; in vec3 nrm; uniform mat4 mvp; uniform vec3 eye; uniform vec3 lpos; out vec3 C;\n"
  "vec3 shade(vec3 p, vec3 n){ vec3 ka=vec3(0.6), kd=vec3(0.7,0.5,0.3), ks=vec3(0.5);\n"
  " vec3 c = ka*vec3(0.2); vec3 l = normalize(lpos-p); vec3 v = normalize(eye-p); float ndl = dot(n,l);\n"
  " if (ndl > 0.0) { vec3 h = normalize(l+v); c += kd*ndl + ks*pow(max(dot(n,h),0.0),40.0); } return c; }\n"
  "void main(){ C = shade(pos, normalize(nrm)); gl_Position = mvp * vec4(pos,1.0); }\n";
static const char *fs_gouraud =
  "#version 130\nin vec3 C; out vec4 color; void main(){ color = vec4(C,1.0); }\n";

static GLuint compile(GLenum type, const char *src) {
  GLuint s = glCreateShader(type); glShaderSource(s, 1, &src, NULL); glCompileShader(s);
  GLint ok; glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) { char log[2000]; glGetShaderInfoLog(s, 2000, NULL, log); fprintf(stderr, "%s\n", log); exit(1); }
  return s;
}

int main(int argc, char **argv) {
  int segments = argc > 1 ? atoi(argv[1]) : 1000;
  int gouraud = argc > 2 && strcmp(argv[2], "gouraud") == 0;
  int W = argc > 3 ? atoi(argv[3]) : 1920, H = argc > 4 ? atoi(argv[4]) : 1080;
  int frames = 20;
  const int attribs[] = { OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_PROFILE, OSMESA_COMPAT_PROFILE,
                          OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 0, 0 };
  OSMesaContext ctx = OSMesaCreateContextAttribs(attribs, NULL);
  if (!ctx) { fprintf(stderr, "no context\n"); return 1; }
  unsigned char *buf = malloc((size_t)W * H * 4);
  if (!OSMesaMakeCurrent(ctx, buf, GL_UNSIGNED_BYTE, W, H)) { fprintf(stderr, "make current\n"); return 1; }
  // The sphere of illum-mesh's `sphere(segments)`.
  int s = segments, t = s / 2;
  int nv = 2 + (t - 1) * s;
  float *pos = malloc(sizeof(float) * 3 * nv);
  int k = 0;
  pos[k++] = 0; pos[k++] = 1; pos[k++] = 0;
  for (int i = 1; i < t; i++) { double th = M_PI * i / t; for (int j = 0; j < s; j++) { double ph = 2 * M_PI * j / s;
    pos[k++] = sin(th) * cos(ph); pos[k++] = cos(th); pos[k++] = -sin(th) * sin(ph); } }
  pos[k++] = 0; pos[k++] = -1; pos[k++] = 0;
  int south = 1 + (t - 1) * s;
  #define R(i, j) (1 + ((i) - 1) * s + ((j) % s))
  size_t ntri = 2 * s + 2 * (size_t)s * (t - 2);
  unsigned *idx = malloc(sizeof(unsigned) * 3 * ntri); size_t m = 0;
  for (int j = 0; j < s; j++) { idx[m++] = 0; idx[m++] = R(1, j); idx[m++] = R(1, j + 1); }
  for (int i = 1; i < t - 1; i++) for (int j = 0; j < s; j++) {
    unsigned a = R(i, j), b = R(i + 1, j), c = R(i + 1, j + 1), d = R(i, j + 1);
    idx[m++] = a; idx[m++] = b; idx[m++] = c; idx[m++] = a; idx[m++] = c; idx[m++] = d; }
  for (int j = 0; j < s; j++) { idx[m++] = south; idx[m++] = R(t - 1, j + 1); idx[m++] = R(t - 1, j); }
  GLuint prog = glCreateProgram();
  glAttachShader(prog, compile(GL_VERTEX_SHADER, gouraud ? vs_gouraud : vs_phong));
  glAttachShader(prog, compile(GL_FRAGMENT_SHADER, gouraud ? fs_gouraud : fs_phong));
  glBindAttribLocation(prog, 0, "pos"); glBindAttribLocation(prog, 1, "nrm"); glLinkProgram(prog); glUseProgram(prog);
  GLuint vao, vbo, ibo; glGenVertexArrays(1, &vao); glBindVertexArray(vao);
  glGenBuffers(1, &vbo); glBindBuffer(GL_ARRAY_BUFFER, vbo); glBufferData(GL_ARRAY_BUFFER, sizeof(float) * 3 * nv, pos, GL_STATIC_DRAW);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, 0); glEnableVertexAttribArray(0);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, 0); glEnableVertexAttribArray(1); // normal = position
  glGenBuffers(1, &ibo); glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo); glBufferData(GL_ELEMENT_ARRAY_BUFFER, sizeof(unsigned) * m, idx, GL_STATIC_DRAW);
  // Perspective (fov_y 40, near 0.1, far 100) * lookAt(eye (0,0,3), origin, up y): a translation by -3 in z.
  float f = 1.0f / tanf(20.0f * M_PI / 180.0f), a = (float)W / H, n = 0.1f, fa = 100.0f;
  float mvp[16] = { f / a, 0, 0, 0,  0, f, 0, 0,  0, 0, (fa + n) / (n - fa), -1,  0, 0, (2 * fa * n) / (n - fa) - 3 * (fa + n) / (n - fa), 3 };
  glUniformMatrix4fv(glGetUniformLocation(prog, "mvp"), 1, GL_FALSE, mvp);
  glUniform3f(glGetUniformLocation(prog, "eye"), 0, 0, 3); glUniform3f(glGetUniformLocation(prog, "lpos"), 3, 4, 5);
  int use_float = argc > 5 && strcmp(argv[5], "float") == 0;
  if (use_float) {
    GLuint fbo, rb[2]; glGenFramebuffers(1, &fbo); glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glGenRenderbuffers(2, rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rb[0]); glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA32F, W, H);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb[0]);
    glBindRenderbuffer(GL_RENDERBUFFER, rb[1]); glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, W, H);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb[1]);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) { fprintf(stderr, "fbo\n"); return 1; }
  }
  glViewport(0, 0, W, H); glEnable(GL_DEPTH_TEST); glEnable(GL_CULL_FACE); glCullFace(GL_BACK); glFrontFace(GL_CCW);
  glClearColor(0.05f, 0.05f, 0.05f, 1);
  double *times = malloc(sizeof(double) * frames);
  for (int i = -1; i < frames; i++) {
    double t0 = now_ms();
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glDrawElements(GL_TRIANGLES, (GLsizei)m, GL_UNSIGNED_INT, 0);
    glFinish();
    if (i >= 0) times[i] = now_ms() - t0;
  }
  qsort(times, frames, sizeof(double), cmp);
  if (use_float) { float *fb = malloc(sizeof(float) * 4 * W * H); glReadPixels(0, 0, W, H, GL_RGBA, GL_FLOAT, fb);
    for (size_t p = 0; p < (size_t)W * H; p++) buf[4 * p] = fb[4 * p] > 0.08f ? 255 : 0; }
  long lit = 0; for (size_t p = 0; p < (size_t)W * H; p++) lit += buf[4 * p] > 20;
  printf("llvmpipe %s%s segments=%d triangles=%zu %dx%d median_ms=%.2f min_ms=%.2f covered=%ld renderer=%s\n", gouraud ? "gouraud" : "phong", use_float ? "-f32" : "",
         segments, m / 3, W, H, times[frames / 2], times[0], lit, (const char *)glGetString(GL_RENDERER));
  return 0;
}
