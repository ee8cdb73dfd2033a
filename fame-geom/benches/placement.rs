//! Part-group placement: one exchange (the chair's legs into the table) and one insertion
//! (the cart's wheels into the chair), each building the full offspring.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use fame_geom::testutil::{box_cart, box_chair, box_table};
use fame_geom::{ExchangeParams, InsertParams, PartId, exchange, insert, place_exchange};

fn placement(c: &mut Criterion) {
    let table = box_table();
    let chair = box_chair();
    let cart = box_cart();
    let table_legs: Vec<PartId> = (1..5).map(PartId).collect();
    let chair_legs: Vec<PartId> = (2..6).map(PartId).collect();
    let wheels: Vec<PartId> = (3..7).map(PartId).collect();
    let exchange_params = ExchangeParams::default();
    let insert_params = InsertParams::default();

    c.bench_function("place_exchange chair legs into table", |b| {
        b.iter(|| {
            place_exchange(
                black_box(&table),
                &table_legs,
                black_box(&chair),
                &chair_legs,
                &exchange_params,
            )
        })
    });
    c.bench_function("exchange chair legs into table", |b| {
        b.iter(|| {
            exchange(
                black_box(&table),
                &table_legs,
                black_box(&chair),
                &chair_legs,
                &exchange_params,
            )
        })
    });
    c.bench_function("insert cart wheels into chair", |b| {
        b.iter(|| insert(black_box(&chair), black_box(&cart), &wheels, &insert_params))
    });
}

criterion_group!(benches, placement);
criterion_main!(benches);
