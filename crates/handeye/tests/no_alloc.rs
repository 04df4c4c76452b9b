//! The static chain (paper eq. 2–4) allocates nothing: counted with a global allocator.
//! (Its speed is measured by the criterion benchmark `geometry`, not here.)

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use handeye::chain;
use handeye::geometry::{Board, Camera, Flange, Se3, Tracker, Transform, World};
use nalgebra::Vector3;

struct Counting;

thread_local! {
    /// Allocations made by this thread only: the test harness's own threads allocate too.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // `try_with`: the thread-local may already be gone while a thread shuts down.
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn static_chain_allocates_nothing() {
    let t = |w: [f64; 3], p: [f64; 3]| Se3::from_rotvec_translation(&Vector3::from(w), &Vector3::from(p));
    let tracker_from_flange: Transform<Tracker, Flange> =
        Transform::from_se3(t([1.2, -0.4, 2.0], [-262.9, -320.8, 2351.0]));
    let tracker_from_world: Transform<Tracker, World> = Transform::from_se3(t([-1.5, 0.2, 0.1], [70.8, 529.6, 2329.0]));
    let world_from_board: Transform<World, Board> = Transform::from_se3(t([0.0, 0.0, 0.0], [51.5, 51.5, 0.0]));
    let camera_from_board: Transform<Camera, Board> = Transform::from_se3(t([2.8, 0.3, -0.2], [-9.2, 108.6, 777.8]));
    let before = allocations();
    let mut x = 0.0;
    for _ in 0..1000 {
        let tb = chain::tracker_from_board(&tracker_from_world, &world_from_board);
        let fc = chain::flange_from_camera(&tracker_from_flange, &tb, &camera_from_board);
        x += std::hint::black_box(fc).se3().translation.x;
    }
    let after = allocations();
    assert!(x.is_finite());
    // The counter itself works: a Vec on this thread is seen.
    let v = std::hint::black_box(vec![1u8; 16]);
    assert!(allocations() > after && v.len() == 16);
    assert_eq!(after - before, 0, "the chain allocated");
}
