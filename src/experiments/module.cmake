# paper-tables runs environments and pipelines as parallel TBB tasks.
target_link_libraries(g2n_experiments PRIVATE TBB::tbb)
