/* Disjoint sets over 0 .. n-1 (parent array; path halving; the smaller index becomes the root). */
#ifndef TN_CORE_UNION_FIND_H
#define TN_CORE_UNION_FIND_H

static inline int tn_uf_find(int *parent, int i)
{
    while (parent[i] != i) {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    return i;
}

static inline void tn_uf_unite(int *parent, int a, int b)
{
    a = tn_uf_find(parent, a), b = tn_uf_find(parent, b);
    if (a != b) parent[a < b ? b : a] = a < b ? a : b;
}
#endif
