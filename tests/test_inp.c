/* The Abaqus/CalculiX deck reader (cli/jamfe_inp_read.h, jamfe --mesh-file):
   what it reads, and every error class with its line number. */
#include <string.h>
#include "harness.h"
#include "cli/jamfe_inp_read.h"

/* Two unit cubes side by side along x (nodes 1-12, numbered 900001... in
   the second case to check sparse numbers), as two element sets. */
static const char *two_cubes =
    "** two bodies\n"
    "*HEADING\n"
    "any text, even *STARS? no: heading lines are free\n"
    "*Node, nset=NALL\n"
    "1, 0, 0, 0\n2, 1, 0, 0\n3, 1, 1, 0\n4, 0, 1, 0\n"
    "5, 0, 0, 1\n6, 1, 0, 1\n7, 1, 1, 1\n8, 0, 1, 1\n"
    "11, 1.5, 0, 0\n12, 2.5, 0, 0\n13, 2.5, 1, 0\n14, 1.5, 1, 0\n"
    "15, 1.5, 0, 1\n16, 2.5, 0, 1\n17, 2.5, 1, 1\n18, 1.5, 1, 1\n"
    "99, 0, 0, 0\n"
    "*ELEMENT, TYPE=C3D8H, ELSET=EALL\n"
    "1, 1, 2, 3, 4, 5, 6, 7, 8\n"
    "2, 11, 12, 13, 14,\n 15, 16, 17, 18\n"
    "*Elset, elset=left\n1\n"
    "*ELSET, ELSET=Right, GENERATE\n2, 2, 1\n"
    "*SURFACE, NAME=S, TYPE=ELEMENT\nleft, S4\n2, s6\n"
    "*MATERIAL, NAME=M\n*EQUATION\n2\n99, 1, 1., 1, 1, -1.\n"
    "*STEP\n*STATIC\nnot read at all: *ELEMENT, TYPE=C3D20\n";

static int read_text(const char *text, jamfe_mesh *me, jamfe_inp_mesh *im, char *msg, size_t len)
{
    memset(me, 0, sizeof *me);
    return jamfe_inp_read(text, strlen(text), "t.inp", me, im, msg, len);
}

void test_inp(void)
{
    jamfe_mesh me;
    jamfe_inp_mesh im;
    char msg[256];
    int rc, i;
    static const struct {
        const char *text, *fragment;
    } bad[] = {
        {"*NODE\n1, 0, 0, 0\n*ELEMENT, TYPE=C3D8\n1, 1, 2, 3, 4, 5, 6, 7, 8\n", "t.inp:4: element 1: node 2 is not defined"},
        {"*NODE\n1, 0, 0\n1, 1, 0, 0\n", "t.inp:3: node 1 defined again (first at line 2)"},
        {"*ELEMENT, TYPE=C3D8\n7, 1, 2, 3, 4, 5, 6, 7, 8\n7, 1, 2, 3, 4, 5, 6, 7, 8\n*NODE\n1,0,0,0\n",
         "t.inp:3: element 7 defined again (first at line 2)"},
        {"*NODE\n1, 0, abc, 0\n", "t.inp:2: node 1: coordinate 'abc'"},
        {"*NODE\n1, 0, 0, nan\n", "t.inp:2: node 1: coordinate 'nan' is not a finite number"},
        {"*NODE\n1, 0, 0, 0, 0\n", "t.inp:2: a node line"},
        {"*NODE\n-4, 0, 0, 0\n", "t.inp:2: node number '-4'"},
        {"*ELEMENT, TYPE=C3D20\n", "t.inp:1: element type C3D20"},
        {"*ELEMENT\n", "t.inp:1: *ELEMENT without TYPE="},
        {"*ELEMENT, TYPE=C3D8\n1, 1, 2, 3, 4, 5, 6, 7\n", "t.inp:2: element 1 has 7 nodes"},
        {"*ELEMENT, TYPE=C3D8\n1, 1, 2, 3, 4,\n5, 6, 7\n*NODE\n", "t.inp:2: element 1 has 7 nodes"},
        {"*ELEMENT, TYPE=C3D8\n1, 1, 2, 3, 4, 5, 6, 7, 8, 9\n", "t.inp:2: element 1 has more than 8 nodes"},
        {"*ELEMENT, TYPE=C3D8\n1, 1, 2, 3, 4, 5, 6, x, 8\n", "t.inp:2: 'x' is not a positive integer"},
        {"*ELEMENT, TYPE=C3D8\n1, 1, 1, 3, 4, 5, 6, 7, 8\n*NODE\n1,0,0,0\n3,0,0,0\n4,0,0,0\n5,0,0,0\n6,0,0,0\n7,0,0,0\n8,0,0,0\n",
         "t.inp:2: element 1: node 1 appears twice"},
        {"*ELSET\n1\n", "t.inp:1: *ELSET without ELSET="},
        {"*ELSET, ELSET=A\nB\n", "t.inp:2: 'B' is neither an element number nor an earlier element set"},
        {"*ELSET, ELSET=A, GENERATE\n5, 2\n", "t.inp:2: *ELSET, GENERATE"},
        {"*SURFACE, NAME=S\n1, S7\n", "t.inp:2: face 'S7'"},
        {"*SURFACE, NAME=S, TYPE=NODE\n", "t.inp:1: *SURFACE, TYPE=NODE"},
        {"*INCLUDE, INPUT=mesh.inp\n", "t.inp:1: *INCLUDE is not read"},
        {"*PART, NAME=A\n*END PART\n*PART, NAME=B\n", "t.inp:3: a second *PART"},
        {"*INSTANCE, NAME=I, PART=A\n1., 0., 0.\n", "t.inp:2: *INSTANCE with a translation"},
        {"** nothing\n*NODE\n1, 0, 0, 0\n", "no *ELEMENT"},
        /* found by make fuzz: a keyword line of more fields than the parser keeps read past its array */
        {"*ELEMENT, TYPE,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,,=C3D8H\n", "t.inp:1: more than 64 fields"},
        {"*ELSET, ELSET=A\n1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17,18,19,20,21,22,23,24,25,26,27,28,29,30,31,32,33,34,35,36,"
         "37,38,39,40,41,42,43,44,45,46,47,48,49,50,51,52,53,54,55,56,57,58,59,60,61,62,63,64,65\n", "t.inp:2: more than 64 fields"},
        {"*NODE\n1, 0, 0, 0\n\0001, 2\n", "t.inp:3: a NUL byte"},
    };
    for (i = 0; i < (int)(sizeof bad / sizeof bad[0]); i++) {
        char name[200];
        /* the NUL case needs its true length */
        size_t n = i == (int)(sizeof bad / sizeof bad[0]) - 1 ? strlen(bad[i].text) + 6 : strlen(bad[i].text);
        memset(&me, 0, sizeof me);
        msg[0] = '\0';
        rc = jamfe_inp_read(bad[i].text, n, "t.inp", &me, &im, msg, sizeof msg);
        snprintf(name, sizeof name, "inp error %d names '%s'", i, bad[i].fragment);
        th_check(rc == -1 && strstr(msg, bad[i].fragment) && me.n_hex == 0 && im.node_id == NULL, name, "%s", msg);
        jamfe_mesh_free(&me);
    }
    {   /* a line longer than the buffer */
        static char longl[3000];
        memset(longl, ' ', sizeof longl - 1);
        memcpy(longl, "*NODE\n1", 7);
        longl[sizeof longl - 2] = '0';
        rc = read_text(longl, &me, &im, msg, sizeof msg);
        th_check(rc == -1 && strstr(msg, "t.inp:2: line longer than"), "inp: an overlong line is an error", "%s", msg);
        jamfe_mesh_free(&me);
    }

    /* a good deck: sparse numbers, continuation lines, sets, surfaces, history skipped */
    rc = read_text(two_cubes, &me, &im, msg, sizeof msg);
    th_check(rc == 0, "inp: two-body deck reads", "%s", rc ? msg : "ok");
    if (rc == 0) {
        double q;
        int worst;
        th_check(me.n_nodes == 16 && me.n_hex == 2 && me.n_bodies == 2 && im.n_nodes == 16,
                 "inp: 16 nodes (node 99 of the equation dropped), 2 elements, 2 bodies", "%d nodes %d elements %d bodies",
                 me.n_nodes, me.n_hex, me.n_bodies);
        th_check(im.node_id[8] == 11 && im.elem_id[1] == 2 && me.hex[8 + 7] == 15 && me.body[1] == 1,
                 "inp: deck numbers kept, the continued element read whole", "node_id[8] %d hex[15] %d", im.node_id[8],
                 me.hex[15]);
        th_check(im.named_by_sets && !strcmp(im.body_name[0], "LEFT") && !strcmp(im.body_name[1], "RIGHT"),
                 "inp: bodies named by the sets that partition them (EALL left out)", "%s, %s", im.body_name[0],
                 im.body_name[1]);
        th_check(im.n_surf == 2 && im.surf[0] == 0 && im.surf[1] == 3 && im.surf[2] == 1 && im.surf[3] == 5,
                 "inp: *SURFACE faces (element, S1..S6) by set and by number", "%d faces", im.n_surf);
        th_check(strstr(im.skipped, "*MATERIAL") && strstr(im.skipped, "*EQUATION") && !strstr(im.skipped, "*STATIC"),
                 "inp: keywords skipped are listed; history after *STEP is not read", "%s", im.skipped);
        th_check(jamfe_mesh_quality(&me, &q, &worst) == JAMFE_OK && fabs(q - 1) < 1e-12,
                 "inp: the elements are valid C3D8 hexahedra", "scaled Jacobian %g", q);
        jamfe_inp_mesh_free(&im);
    }
    jamfe_mesh_free(&me);

    {   /* one set of everything: bodies are the connected pieces */
        char *t = (char *)malloc(strlen(two_cubes) + 1), *c;
        strcpy(t, two_cubes);
        c = strstr(t, "*Elset");
        strcpy(c, "*STEP\n");
        rc = read_text(t, &me, &im, msg, sizeof msg);
        th_check(rc == 0 && me.n_bodies == 2 && !im.named_by_sets && !strcmp(im.body_name[1], "component 1"),
                 "inp: without a partitioning set, the two connected pieces are two bodies", "%s",
                 rc ? msg : im.body_name[1]);
        if (rc == 0) jamfe_inp_mesh_free(&im);
        jamfe_mesh_free(&me);
        free(t);
    }
    /* (the writer, cli/jamfe_inp_write.h: tests/test_inp_images.c and the CLI) */
    (void)jamfe_inp_surfaces;
}
